"""Sweep stores that cannot be fooled: every damaged, foreign, copied or mis-sized chunk
is detected, reported and recomputed; damaged manifests are rebuilt or refused on one
line; concurrent writers and full disks; kill -9 at random moments, then a bit-identical
resume."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import manipulability as mp
from manipulability import _files, sweep

ROOT = Path(__file__).resolve().parents[1]
INDICES = ("measure", "min_length", "is_singular")


def builder(points):
    """A cheap planar 2R arm at q = point: J_T = [[-l1 s1 - l2 s12, -l2 s12], [...]]."""
    q1, q2 = points[:, 0], points[:, 1]
    l1, l2 = 1.0, 0.7
    jt = np.stack([np.stack([-l1 * np.sin(q1) - l2 * np.sin(q1 + q2), -l2 * np.sin(q1 + q2)], -1),
                   np.stack([l1 * np.cos(q1) + l2 * np.cos(q1 + q2), l2 * np.cos(q1 + q2)], -1)],
                  -2)
    return np.zeros((len(points), 0, 2)), jt, [0, 1]


def points(n=50, seed=0):
    return np.random.default_rng(seed).uniform(-3, 3, size=(n, 2))


PTS = points()


def reference():
    return sweep.evaluate(builder, PTS, indices=INDICES, chunk=8)


def stored(store, **kw):
    return sweep.evaluate(builder, kw.pop("pts", PTS), indices=INDICES, chunk=8, store=store,
                          tag="2r", **kw)


def same(a, b):
    for name in INDICES:
        np.testing.assert_array_equal(a[name], b[name])     # bit for bit (nan == nan)
    np.testing.assert_array_equal(a.failed, b.failed)
    assert a.errors == b.errors


def no_temporaries(store):
    return not [p for p in Path(store).iterdir() if p.name.endswith(".partial")]


# -------------------------------------------------------------------- damaged chunks
def _truncate(p):
    p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2])


def _flip_data(p):
    data = bytearray(p.read_bytes())
    start = data.find(b"value_measure.npy")      # the member's local header
    end = data.find(b"PK", start + 1)            # the next header: the member's data ends here
    data[end - 1] ^= 0x01                        # the last byte of the last point's value
    p.write_bytes(bytes(data))


def _flip_everywhere(p):
    data = bytearray(p.read_bytes())
    for i in range(0, len(data), 97):
        data[i] ^= 0x55
    p.write_bytes(bytes(data))


def _empty(p):
    p.write_bytes(b"")


def _garbage(p):
    p.write_bytes(b"not a zip file at all\n" * 10)


def _npy_not_npz(p):
    with open(p, "wb") as f:
        np.save(f, np.zeros(8))


def _copy_of_other_chunk(p):
    shutil.copyfile(p.with_name("chunk-000000.npz"), p)


def _no_fingerprint(p):   # an old-format chunk (before fingerprints)
    with np.load(p) as d:
        arrays = {k: d[k] for k in d.files if k != "meta"}
    with open(p, "wb") as f:
        np.savez(f, **arrays)


def _wrong_size(p, *, say_so=False):
    with np.load(p) as d:
        arrays = {k: d[k] for k in d.files}
    arrays = {k: (v[:5] if v.ndim else v) for k, v in arrays.items()}
    if say_so:                                   # a fingerprint that admits the short range
        meta = json.loads(str(arrays["meta"]))
        meta["stop"] = meta["start"] + 5
        arrays["meta"] = json.dumps(meta)
    with open(p, "wb") as f:
        np.savez(f, **arrays)


def _tampered_values(p):   # consistent file, values changed: the checksum catches it
    with np.load(p) as d:
        arrays = {k: d[k] for k in d.files}
    arrays["value_measure"] = arrays["value_measure"] + 1.0
    with open(p, "wb") as f:
        np.savez(f, **arrays)


def _huge_header(p):   # a member claiming 10^12 entries: refused before allocating
    import io
    import zipfile
    buf = io.BytesIO()
    with zipfile.ZipFile(p) as src, zipfile.ZipFile(buf, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "value_measure.npy":
                header = np.lib.format.header_data_from_array_1_0(np.zeros(3))
                header["shape"] = (10**12,)
                out = io.BytesIO()
                np.lib.format.write_array_header_1_0(out, header)
                data = out.getvalue() + b"\0" * 64
            dst.writestr(info.filename, data)
    p.write_bytes(buf.getvalue())


def _directory(p):
    p.unlink()
    p.mkdir()


DAMAGE = {"truncated": (_truncate, "damaged or truncated"),
          "byte flipped in the data": (_flip_data, ""),
          "bytes flipped everywhere": (_flip_everywhere, "damaged"),
          "empty": (_empty, "damaged"),
          "garbage": (_garbage, "damaged"),
          "an .npy, not an .npz": (_npy_not_npz, "damaged"),
          "a copy of chunk 0": (_copy_of_other_chunk, "file of chunk 0"),
          "old format, no fingerprint": (_no_fingerprint, "no 'meta'"),
          "wrong number of points": (_wrong_size, "shape (5,), expected (8,)"),
          "wrong point range": (lambda p: _wrong_size(p, say_so=True), "holds points 24..29"),
          "values changed, file consistent": (_tampered_values, "checksum"),
          "header claims 10^12 entries": (_huge_header, "shape (1000000000000,)"),
          "a directory": (_directory, "damaged")}


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_every_kind_of_damaged_chunk_is_detected_reported_and_recomputed(tmp_path, kind, caplog):
    ref = reference()
    stored(tmp_path)
    damage, words = DAMAGE[kind]
    victim = tmp_path / "chunk-000003.npz"
    damage(victim)
    if kind == "a directory":
        with pytest.raises(mp.StoreError, match=r"chunk-000003\.npz"):
            stored(tmp_path)      # cannot be replaced by a file: one line, nothing lost
        victim.rmdir()
        again = stored(tmp_path)
        assert again.computed_chunks == 1
        same(again, ref)
        return
    with caplog.at_level("WARNING", logger="manipulability.sweep"):
        again = stored(tmp_path)
    assert again.computed_chunks == 1 and again.loaded_chunks == 6
    assert len(again.repairs) == 1 and again.repairs[0].startswith("chunk-000003.npz")
    assert words in again.repairs[0] and again.repairs[0].endswith("recomputed")
    assert "chunk-000003.npz" in caplog.text
    same(again, ref)
    third = stored(tmp_path)       # repaired for good
    assert third.computed_chunks == 0 and third.repairs == ()
    same(third, ref)


def test_a_chunk_of_another_sweep_is_detected(tmp_path):
    other = tmp_path / "other"
    stored(other, pts=points(seed=1))
    stored(tmp_path)
    shutil.copyfile(other / "chunk-000002.npz", tmp_path / "chunk-000002.npz")
    again = stored(tmp_path)
    assert again.computed_chunks == 1 and "another sweep" in again.repairs[0]
    same(again, reference())


def test_a_store_whose_manifest_was_deleted_still_detects_foreign_chunks(tmp_path):
    stored(tmp_path, pts=points(seed=1))
    (tmp_path / "manifest.json").unlink()
    res = stored(tmp_path)
    assert res.loaded_chunks == 0 and res.computed_chunks == 7
    assert any("manifest.json was missing" in r for r in res.repairs)
    same(res, reference())


@pytest.mark.parametrize("content, words", [
    ("", "is empty"), ('{"fingerprint": "abc', "not valid JSON"), ("[1, 2]", "not a sweep manifest"),
    ('"text"', "not a sweep manifest"), ("{}", "not a sweep manifest"),
    ('{"fingerprint": 5}', "not a sweep manifest"), (b"\xff\xfe\x00", "cannot be read"),
])
def test_a_damaged_manifest_is_rebuilt_from_the_chunks_fingerprints(tmp_path, content, words):
    stored(tmp_path)
    m = tmp_path / "manifest.json"
    m.write_bytes(content if isinstance(content, bytes) else content.encode())
    res = stored(tmp_path)
    assert res.loaded_chunks == 7 and res.computed_chunks == 0
    assert len(res.repairs) == 1 and words in res.repairs[0] and "rebuilt" in res.repairs[0]
    same(res, reference())
    assert json.loads(m.read_text())["format"] == sweep.STORE_FORMAT
    assert stored(tmp_path).repairs == ()


def test_a_damaged_manifest_over_another_sweeps_chunks_is_one_line(tmp_path):
    stored(tmp_path, pts=points(seed=1))
    (tmp_path / "manifest.json").write_text("{")
    with pytest.raises(mp.InputError, match="chunks belong to a different sweep"):
        stored(tmp_path)


def test_a_foreign_manifest_is_refused(tmp_path):
    stored(tmp_path, pts=points(seed=1))
    with pytest.raises(mp.InputError, match="holds a different sweep"):
        stored(tmp_path)


def test_a_store_path_that_is_a_file_is_one_line(tmp_path):
    f = tmp_path / "store"
    f.write_text("x")
    with pytest.raises(mp.InputError, match="is a file, not a folder"):
        stored(f)
    with pytest.raises(mp.StoreError, match="cannot create store"):
        stored(f / "sub")


def test_a_manifest_that_is_a_directory_is_one_line(tmp_path):
    (tmp_path / "manifest.json").mkdir()
    with pytest.raises(mp.StoreError, match=r"manifest\.json"):
        stored(tmp_path)


# -------------------------------------------------------------------------- full disk
def test_a_full_disk_is_one_line_leaves_no_temporary_and_resumes_bit_identical(tmp_path,
                                                                                 monkeypatch):
    ref = reference()
    real_savez = np.savez
    calls = {"n": 0}

    def failing_savez(file, **arrays):
        calls["n"] += 1
        if calls["n"] == 4:                    # the fourth chunk: half written, then ENOSPC
            file.write(b"PK\x03\x04 half a chunk")
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_savez(file, **arrays)

    monkeypatch.setattr(sweep.np, "savez", failing_savez)
    with pytest.raises(mp.StoreError) as exc:
        stored(tmp_path)
    assert "No space left on device" in str(exc.value) and "\n" not in str(exc.value)
    assert no_temporaries(tmp_path)
    assert sorted(p.name for p in tmp_path.glob("chunk-*")) == [
        "chunk-000000.npz", "chunk-000001.npz", "chunk-000002.npz"]
    monkeypatch.setattr(sweep.np, "savez", real_savez)     # space freed
    again = stored(tmp_path)
    assert again.loaded_chunks == 3 and again.computed_chunks == 4 and again.repairs == ()
    same(again, ref)


def test_a_failing_rename_leaves_no_temporary(tmp_path, monkeypatch):
    def failing_replace(src, dst):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(_files.os, "replace", failing_replace)
    with pytest.raises(mp.StoreError, match="Input/output error"):
        stored(tmp_path)
    assert no_temporaries(tmp_path)


def test_temporary_names_are_unique_per_process_and_call(tmp_path):
    target = tmp_path / "chunk-000000.npz"
    names = {_files.temporary_path(target).name for _ in range(50)}
    assert len(names) == 50 and all(f".{os.getpid()}." in n for n in names)


# ------------------------------------------------------------- other processes
_SCRIPT = textwrap.dedent("""
    import sys, time
    import numpy as np
    sys.path.insert(0, {tests!r})
    from test_sweep_store import builder, points, INDICES
    from manipulability import sweep

    def slow(p):
        time.sleep({delay})
        return builder(p)

    sweep.evaluate(slow, points(), indices=INDICES, chunk=8, store=sys.argv[1], tag="2r")
    print("done")
""")


def _script(tmp_path, delay):
    path = tmp_path / "run_sweep.py"
    path.write_text(_SCRIPT.format(tests=str(Path(__file__).parent), delay=delay))
    return path


def _env():
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"),
                                                         os.environ.get("PYTHONPATH", "")])}


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_kill_9_at_random_moments_then_resume_is_bit_identical(tmp_path):
    store = tmp_path / "store"
    script = _script(tmp_path, delay=0.05)
    rng = np.random.default_rng(7)
    killed = 0
    for _ in range(4):
        proc = subprocess.Popen([sys.executable, str(script), str(store)], env=_env(),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 60
        while not (store / "manifest.json").exists() and proc.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.005)            # the sweep has started: now kill it at a random moment
        time.sleep(float(rng.uniform(0.08, 0.3)))
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            killed += 1
        proc.wait(timeout=30)
    assert killed >= 1
    res = stored(store)       # resume in this process: every chunk either loads or is computed
    assert res.loaded_chunks >= 1
    same(res, reference())
    assert stored(store).computed_chunks == 0


def test_two_concurrent_writers_both_finish_with_identical_results(tmp_path):
    store = tmp_path / "store"
    script = _script(tmp_path, delay=0.02)
    procs = [subprocess.Popen([sys.executable, str(script), str(store)], env=_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
        assert out.strip() == "done"
    assert no_temporaries(store)
    res = stored(store)
    assert res.computed_chunks == 0 and res.repairs == ()
    same(res, reference())
