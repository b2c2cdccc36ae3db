"""The input checks refuse what they cannot honestly use, naming the argument and the fault."""

from __future__ import annotations

import numpy as np
import pytest

import manipulability as mp
from manipulability import _validation as v

JC = np.zeros((0, 2))
JT = np.eye(2)


@pytest.mark.parametrize("bad, words", [
    (JT + 1j, ["J_T", "complex"]),
    (np.ma.masked_array(JT, mask=[[1, 0], [0, 0]]), ["J_T", "masked"]),
    ([["1", "0"], ["0", "1"]], ["J_T", "<U1"]),
    (None, ["J_T", "None"]),
    (np.array([[1, 0], [0, 1]], dtype=object), ["J_T", "dtype object"]),
    ([[1, None], [0, 1]], ["J_T", "None at index [0, 1]"]),
    (np.eye(2).astype("datetime64[s]"), ["J_T", "datetime64"]),
    ("eye", ["J_T", "the string 'eye'"]),
])
def test_arrays_that_are_not_real_numbers_are_refused_naming_argument_and_dtype(bad, words):
    with pytest.raises(mp.InputError) as exc:
        mp.analyze(JC, bad, [0, 1])
    for w in words:
        assert w in str(exc.value)


def test_complex_imaginary_part_is_never_dropped_silently():
    with pytest.raises(mp.InputError, match="complex"):
        v.check_finite_array(np.array([1.0 + 0j]), "x")   # even a zero imaginary part


@pytest.mark.parametrize("active, word", [
    ([True, 2], "mixes booleans and indices"),
    ([0, 1.5], "1.5"),
    ([np.inf, 1], "inf"),
    ([np.nan, 1], "nan"),
    ("01", "the string '01'"),
    (None, "None"),
    (0, "the scalar 0"),
    ([2**70], "out of range"),
    (np.array([1 + 0j]), "complex"),
])
def test_active_is_refused_naming_the_value(active, word):
    with pytest.raises(mp.InputError) as exc:
        mp.analyze(np.zeros((0, 3)), np.eye(3), active)
    assert word in str(exc.value) and "-9223372036854775808" not in str(exc.value)


def test_whole_float_indices_and_masks_still_work():
    assert v.check_active([0.0, 2.0], 3).tolist() == [0, 2]
    assert v.check_active([True, False, True], 3).tolist() == [0, 2]
    assert v.check_active(np.array([2, 0], dtype=np.uint8), 3).tolist() == [2, 0]


@pytest.mark.parametrize("rtol", ["1e-9", True, False, 1j, np.array([1e-9, 1e-9]), b"1"])
def test_rtol_must_be_a_real_number(rtol):
    with pytest.raises(mp.InputError, match="rtol"):
        mp.analyze(JC, JT, [0, 1], rtol=rtol)


def test_rtol_as_a_numpy_scalar_is_fine():
    assert mp.analyze(JC, JT, [0, 1], rtol=np.float32(1e-6)).rtol == pytest.approx(1e-6)


@pytest.mark.parametrize("labels, word", [("vx", "single string"), ("ab", "single string"),
                                          ([1, 2], "entry 0"), (5, "sequence")])
def test_task_labels_are_a_sequence_of_strings(labels, word):
    with pytest.raises(mp.InputError, match=word):
        mp.analyze(JC, JT, [0, 1], task_labels=labels)


def test_an_enormous_broadcast_batch_says_how_large_it_is():
    huge = np.broadcast_to(JT, (10**12, 2, 2))
    with pytest.raises(mp.InputError, match=r"too large: shape \(1000000000000, 2, 2\)"):
        mp.analyze(JC, huge, [0, 1])


@pytest.mark.parametrize("scale", [1e308, 1.7e308, 1e301])
def test_entries_near_the_float_maximum_are_refused_not_an_svd_failure(scale):
    for jc, jt in ((JC, JT * scale), (np.array([[1.0, 1.0, 0.0]]) * scale, np.eye(3)[:2])):
        with pytest.raises(mp.InputError, match="too large to compute with"):
            mp.analyze(jc, jt, [0])


@pytest.mark.parametrize("scale", [1e-308, 5e-324])
def test_matrices_of_subnormal_numbers_are_refused(scale):
    with pytest.raises(mp.InputError, match="too small to compute with"):
        mp.analyze(np.array([[1.0, 1.0, 0.0]]) * scale, np.eye(3)[:2], [0])


def test_large_but_representable_inputs_give_the_scaled_answer():
    rng = np.random.default_rng(0)
    jc, jt = rng.normal(size=(2, 5)), rng.normal(size=(3, 5))
    ref = mp.analyze(jc, jt, [0, 1, 2])
    for s in (1e-290, 1e290):
        res = mp.analyze(jc * s, jt, [0, 1, 2])       # J_C rows are homogeneous
        assert res.kinds == ref.kinds
        np.testing.assert_allclose(res.velocity_ellipsoid.lengths,
                                   ref.velocity_ellipsoid.lengths, rtol=1e-9)
    res = mp.analyze(jc, jt * 1e290, [0, 1, 2])
    np.testing.assert_allclose(res.velocity_ellipsoid.lengths / 1e290,
                               ref.velocity_ellipsoid.lengths, rtol=1e-9)


def test_check_array_size_refuses_a_broadcast_too_large_to_allocate():
    with pytest.raises(mp.InputError, match=r"too large: shape \(1000000, 1000000, 2, 2\)"):
        v.check_array_size((10**6, 10**6, 2, 2), "J_T broadcast with J_C")
    v.check_array_size((10, 2, 2), "J_T")


def test_two_batches_that_broadcast_too_large_give_the_library_error():
    jc = np.broadcast_to(np.zeros((1, 1, 0, 2)), (10**6, 1, 0, 2))
    jt = np.broadcast_to(np.eye(2), (1, 10**6, 2, 2))
    with pytest.raises(mp.InputError, match="too large"):
        mp.analyze(jc, jt, [0, 1])


@pytest.mark.parametrize("where", [(0, 0, 0), (4, 1, 2), (9, 2, 1)])
@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 2e300])
def test_a_stack_checked_in_chunks_names_the_bad_entry_as_before(monkeypatch, where, value):
    """A float64 stack is checked chunk by chunk (:data:`CHECK_CHUNK` matrices); a bad
    entry anywhere, in the first chunk or the last, gets the message of the general
    check."""
    monkeypatch.setattr(v, "CHECK_CHUNK", 3)
    stack = np.random.default_rng(0).normal(size=(10, 3, 4))
    stack[where] = value
    with pytest.raises(mp.InputError) as chunked:
        v.check_matrix_stack(stack, "J_C")
    with pytest.raises(mp.InputError) as general:
        v.check_finite_array(stack, "J_C")
    assert str(chunked.value) == str(general.value)
    assert str(list(where)) in str(chunked.value)


def test_a_stack_checked_in_chunks_refuses_a_tiny_matrix_and_keeps_the_array(monkeypatch):
    monkeypatch.setattr(v, "CHECK_CHUNK", 2)
    stack = np.random.default_rng(1).normal(size=(2, 5, 3, 4))
    assert v.check_matrix_stack(stack, "J_C") is stack         # no copy
    strided = stack[:, ::2]                                     # not contiguous: general path
    np.testing.assert_array_equal(v.check_matrix_stack(strided, "J_C"), strided)
    stack[1, 3] *= 1e-305
    with pytest.raises(mp.InputError, match=r"too small to compute with \(batch index \[1, 3\]\)"):
        v.check_matrix_stack(stack, "J_C")


@pytest.mark.parametrize("batch_t", [(4,), (1,), ()])
def test_analyze_keeps_its_own_copies_made_while_checking(batch_t):
    """The copies :func:`analyze` keeps are made in the checking pass: changing the
    arrays passed in afterwards changes nothing, broadcast batches included."""
    rng = np.random.default_rng(2)
    jc = rng.normal(size=(4, 3, 6))
    jt = rng.normal(size=(*batch_t, 2, 6))
    res = mp.analyze(jc, jt, [0, 1, 2], structure=None)
    before = mp.analyze(jc.copy(), jt.copy(), [0, 1, 2], structure=None).velocity_ellipsoid.lengths
    assert not np.shares_memory(res.J_C, jc) and not np.shares_memory(res.J_T, jt)
    assert not res.J_C.flags.writeable and not res.J_T.flags.writeable
    np.testing.assert_array_equal(res.J_C, jc)
    jc[...] = 0.0
    jt[...] = 0.0
    np.testing.assert_array_equal(res.velocity_ellipsoid.lengths, before)
    assert res.J_C.any() and res.J_T.any()


def test_analyze_copies_an_array_subclass_it_was_given(tmp_path):
    """A memory map (an ndarray subclass: the general check hands back a view of its
    memory) is copied too, so that writing the file afterwards changes nothing."""
    rng = np.random.default_rng(3)
    jc = rng.normal(size=(5, 3, 6))
    mm = np.memmap(tmp_path / "jc.dat", dtype=float, mode="w+", shape=jc.shape)
    mm[:] = jc
    res = mp.analyze(mm, rng.normal(size=(5, 2, 6)), [0, 1, 2])
    assert not np.shares_memory(res.J_C, mm)
    mm[:] = 0.0
    np.testing.assert_array_equal(res.J_C, jc)
