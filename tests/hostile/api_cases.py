"""Malformed calls of the Python API, each with the library exception it must raise and
the words its message must hold (the argument and what arrived).

``API_CASES``: ``(id, call, exception, words)``; ``call()`` takes no arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

import manipulability as mp
from manipulability import contacts, ellipsoid, linalg, models, spatial, sweep

JC = np.zeros((0, 2))
JT = np.eye(2)
E = mp.InputError


def _analyze(jc: Any = JC, jt: Any = JT, active: Any = (0, 1), **kw: Any) -> Callable[[], Any]:
    def call() -> Any:
        res = mp.analyze(jc, jt, list(active) if isinstance(active, tuple) else active, **kw)
        return res.velocity_ellipsoid.lengths
    return call


def _good_builder(p: Any) -> Any:
    return np.zeros((len(p), 0, 2)), np.tile(np.eye(2), (len(p), 1, 1)), [0, 1]


def _sweep(builder: Any = _good_builder, pts: Any = None, **kw: Any) -> Callable[[], Any]:
    return lambda: sweep.evaluate(builder, np.ones((3, 2)) if pts is None else pts, **kw)


def _result() -> Any:
    return sweep.evaluate(_good_builder, np.ones((3, 2)), indices=("measure",))


_PLANAR_2R = models.get("planar-2r")

API_CASES: list[tuple[str, Callable[[], Any], type[BaseException], tuple[str, ...]]] = [
    # --- arrays that are not honestly real numbers
    ("J_T complex", _analyze(jt=JT + 1j), E, ("J_T", "complex")),
    ("J_T complex zero imaginary", _analyze(jt=JT + 0j), E, ("J_T", "complex")),
    ("J_C complex", _analyze(jc=np.zeros((1, 2)) + 1j), E, ("J_C", "complex")),
    ("J_T masked", _analyze(jt=np.ma.masked_array(JT, mask=[[1, 0], [0, 0]])), E,
     ("J_T", "masked")),
    ("J_T masked no mask", _analyze(jt=np.ma.masked_array(JT)), E, ("J_T", "masked")),
    ("J_T strings", _analyze(jt=[["1", "0"], ["0", "1"]]), E, ("J_T", "<U1")),
    ("J_T bytes", _analyze(jt=np.array([[b"1", b"0"], [b"0", b"1"]])), E, ("J_T", "|S1")),
    ("J_T one string", _analyze(jt="eye"), E, ("J_T", "the string 'eye'")),
    ("J_T None", _analyze(jt=None), E, ("J_T", "None")),
    ("J_C None", _analyze(jc=None), E, ("J_C", "None")),
    ("J_T object array", _analyze(jt=np.array([[1, 0], [0, 1]], dtype=object)), E,
     ("J_T", "dtype object")),
    ("J_T list with None", _analyze(jt=[[1, None], [0, 1]]), E, ("J_T", "None at index [0, 1]")),
    ("J_T list with string", _analyze(jt=[[1, "x"], [0, 1]]), E, ("J_T",)),
    ("J_T list with dict", _analyze(jt=[[1, {}], [0, 1]]), E, ("J_T", "dict")),
    ("J_T datetime", _analyze(jt=np.eye(2).astype("datetime64[s]")), E, ("J_T", "datetime64")),
    ("J_T timedelta", _analyze(jt=np.eye(2).astype("timedelta64[s]")), E, ("J_T", "timedelta64")),
    ("J_T structured", _analyze(jt=np.zeros((2, 2), dtype=[("a", float)])), E, ("J_T", "dtype")),
    ("J_T dict", _analyze(jt={"a": 1}), E, ("J_T", "dict")),
    ("J_T ragged", _analyze(jt=[[1, 0], [0]]), E, ("J_T", "real numbers")),
    ("J_T generator", _analyze(jt=(x for x in range(3))), E, ("J_T", "generator")),
    ("J_T 1-D", _analyze(jt=[1, 0]), E, ("J_T", "at least 2 dimensions")),
    ("J_T scalar", _analyze(jt=1.0), E, ("J_T", "at least 2 dimensions")),
    ("J_T nan", _analyze(jt=[[np.nan, 0], [0, 1]]), E, ("J_T", "nan", "[0, 0]")),
    ("J_T inf", _analyze(jt=[[1, 0], [0, -np.inf]]), E, ("J_T", "-inf", "[1, 1]")),
    ("J_T huge int", _analyze(jt=[[10**400, 0], [0, 1]]), E, ("J_T", "too large for a float")),
    ("J_T longdouble overflow", _analyze(jt=np.eye(2, dtype=np.longdouble)
                                         * np.longdouble("1e4000")), E, ("J_T",)),
    ("J_T 1e308", _analyze(jt=JT * 1e308), E, ("J_T", "too large to compute with")),
    ("J_T -1.7e308", _analyze(jt=JT * -1.7e308), E, ("J_T", "too large to compute with")),
    ("J_C 1e305", _analyze(jc=np.array([[1e305, 1e305]]), jt=JT), E, ("J_C", "too large")),
    ("J_C subnormal", _analyze(jc=np.array([[5e-324, 5e-324]])), E, ("J_C", "too small")),
    ("J_T subnormal batch", _analyze(jt=np.stack([JT, JT * 1e-310])), E,
     ("J_T", "too small", "batch index [1]")),
    ("J_T 10^12 batch", _analyze(jt=np.broadcast_to(JT, (10**12, 2, 2))), E,
     ("J_T", "too large", "1000000000000")),
    ("J_C 10^11 batch", _analyze(jc=np.broadcast_to(np.zeros((1, 2)), (10**11, 1, 2))), E,
     ("J_C", "too large")),
    ("columns differ", _analyze(jt=np.eye(3)), E, ("same number of columns",)),
    ("batches differ", _analyze(jc=np.zeros((2, 0, 2)), jt=np.zeros((3, 2, 2))), E,
     ("do not broadcast",)),
    # --- active
    ("active bool and int", _analyze(jt=np.eye(3), jc=np.zeros((0, 3)), active=[True, 2]), E,
     ("active", "mixes booleans")),
    ("active int and numpy bool", _analyze(active=[0, np.True_]), E, ("mixes booleans",)),
    ("active 1.5", _analyze(active=[0, 1.5]), E, ("active", "1.5")),
    ("active inf", _analyze(active=[np.inf, 1]), E, ("active", "inf")),
    ("active -inf", _analyze(active=[-np.inf]), E, ("active", "-inf")),
    ("active nan", _analyze(active=[np.nan, 1]), E, ("active", "nan")),
    ("active 2.0 out of range", _analyze(active=[2.0]), E, ("out of range",)),
    ("active huge int", _analyze(active=[2**70]), E, ("out of range",)),
    ("active negative", _analyze(active=[-1]), E, ("index -1 is out of range",)),
    ("active uint overflow", _analyze(active=np.array([2**63], dtype=np.uint64)), E,
     ("out of range",)),
    ("active repeated", _analyze(active=[1, 1]), E, ("repeated",)),
    ("active string", _analyze(active="01"), E, ("active", "the string '01'")),
    ("active None", _analyze(active=None), E, ("active", "None")),
    ("active scalar", _analyze(active=0), E, ("the scalar 0",)),
    ("active complex", _analyze(active=np.array([1 + 0j])), E, ("active", "complex")),
    ("active object", _analyze(active=[0, "1"]), E, ("active",)),
    ("active mask wrong length", _analyze(active=[True, False, True]), E, ("shape (2,)",)),
    ("active 2-D", _analyze(active=[[0, 1]]), E, ("1-D",)),
    ("active masked", _analyze(active=np.ma.masked_array([0, 1])), E, ("masked",)),
    # --- rtol, labels, weights
    ("rtol string", _analyze(rtol="1e-9"), E, ("rtol", "the string '1e-9'")),
    ("rtol True", _analyze(rtol=True), E, ("rtol", "True")),
    ("rtol False", _analyze(rtol=False), E, ("rtol", "False")),
    ("rtol complex", _analyze(rtol=1j), E, ("rtol",)),
    ("rtol array", _analyze(rtol=np.array([1e-9, 1e-9])), E, ("rtol",)),
    ("rtol nan", _analyze(rtol=float("nan")), E, ("rtol", "nan")),
    ("rtol 1", _analyze(rtol=1.0), E, ("rtol", "[0, 1)")),
    ("rtol negative", _analyze(rtol=-1e-9), E, ("rtol",)),
    ("task_labels one string", _analyze(task_labels="vx"), E, ("task_labels", "single string")),
    ("task_labels ints", _analyze(task_labels=[1, 2]), E, ("task_labels", "entry 0")),
    ("task_labels not iterable", _analyze(task_labels=5), E, ("task_labels",)),
    ("task_labels wrong count", _analyze(task_labels=["a"]), E, ("task_labels", "1 labels")),
    ("task_weight string", _analyze(task_weight="12"), E, ("task_weight", "string")),
    ("task_weight complex", _analyze(task_weight=[1j, 1]), E, ("task_weight", "complex")),
    ("task_weight negative", _analyze(task_weight=[-1.0, 1.0]), E, ("positive definite",)),
    ("task_weight asymmetric", _analyze(task_weight=[[1.0, 1.0], [0.0, 1.0]]), E, ("symmetric",)),
    ("active_weight None entries", _analyze(active_weight=[None, 1]), E, ("active_weight",)),
    ("active_weight 1e308", _analyze(active_weight=[1e308, 1]), E, ("active_weight", "too large")),
    # --- results and other public functions
    ("statics complex", lambda: mp.analyze(JC, JT, [0, 1]).statics([1j, 0]), E, ("f_T", "complex")),
    ("statics string", lambda: mp.analyze(JC, JT, [0, 1]).statics("10"), E, ("f_T",)),
    ("statics None", lambda: mp.analyze(JC, JT, [0, 1]).statics(None), E, ("f_T", "None")),
    ("statics 1e308", lambda: mp.analyze(JC, JT, [0, 1]).statics([1e308, 0]), E,
     ("f_T", "too large")),
    ("rotation_about angle string", lambda: spatial.rotation_about([0, 0, 1], "1"), E,
     ("angle", "string")),
    ("rotation_about angle None", lambda: spatial.rotation_about([0, 0, 1], None), E,
     ("angle", "None")),
    ("rotation_about angle inf", lambda: spatial.rotation_about([0, 0, 1], np.inf), E,
     ("angle", "inf")),
    ("rotation_about axis complex", lambda: spatial.rotation_about([0, 0, 1j], 1.0), E,
     ("axis", "complex")),
    ("skew string", lambda: spatial.skew("abc"), E, ("string",)),
    ("ellipsoid coordinates complex", lambda: mp.analyze(JC, JT, [0, 1]).velocity_ellipsoid
     .coordinates([1j, 0]), E, ("x", "complex")),
    ("ellipsoid radius None", lambda: mp.analyze(JC, JT, [0, 1]).velocity_ellipsoid.radius(None),
     E, ("direction", "None")),
    ("ellipsoid complex axes", lambda: ellipsoid.Ellipsoid(np.eye(2) + 1j, np.ones(2)), E,
     ("complex",)),
    ("decide_rank rtol string", lambda: linalg.decide_rank("x", np.ones(3), "1e-9"), E, ("rtol",)),
    ("with_task string labels", lambda: _PLANAR_2R.with_task(np.eye(2), "vx"), E,
     ("task_labels", "single string")),
    ("with_task strings", lambda: _PLANAR_2R.with_task([["a", "b"]]), E, ("J_T",)),
    ("system analyze rtol string", lambda: _PLANAR_2R.analyze(rtol="1"), E, ("rtol",)),
    ("models.get None", lambda: models.get(None), E, ("unknown model None",)),
    ("models.get escape", lambda: models.get("\x1b[31m"), E, ("unknown model '\\x1b[31m'",)),
    ("contact mu string", lambda: contacts.point_with_friction("0.5"), E, ("mu",)),
    ("contact mu complex", lambda: contacts.point_with_friction(0.5j), E, ("mu",)),
    ("contact mu inf", lambda: contacts.point_with_friction(np.inf), E, ("mu",)),
    ("contact mu bool", lambda: contacts.point_with_friction(True), E, ("mu", "True")),
    ("contact model unknown", lambda: contacts.contact_model("pointy"), E,
     ("unknown contact", "expected one of")),
    # --- sweeps
    ("sweep points complex", _sweep(pts=np.ones((3, 2)) + 1j), E, ("points", "complex")),
    ("sweep points 3-D", _sweep(pts=np.ones((3, 2, 1))), E, ("points", "(N, d)")),
    ("sweep points string", _sweep(pts="grid"), E, ("points", "string")),
    ("sweep chunk string", _sweep(chunk="8"), E, ("chunk", "'8'")),
    ("sweep chunk float", _sweep(chunk=2.5), E, ("chunk", "2.5")),
    ("sweep chunk inf", _sweep(chunk=np.inf), E, ("chunk", "inf")),
    ("sweep chunk nan", _sweep(chunk=np.nan), E, ("chunk", "nan")),
    ("sweep chunk bool", _sweep(chunk=True), E, ("chunk", "True")),
    ("sweep chunk zero", _sweep(chunk=0), E, ("chunk",)),
    ("sweep indices string", _sweep(indices="measure"), E, ("indices", "sequence")),
    ("sweep indices None", _sweep(indices=None), E, ("indices",)),
    ("sweep indices unknown", _sweep(indices=("measur",)), E, ("unknown index 'measur'",)),
    ("sweep indices empty", _sweep(indices=()), E, ("at least one",)),
    ("sweep store int", _sweep(store=5), E, ("store", "folder path")),
    ("sweep tag int", _sweep(store="unused-store-dir-never-created", tag=5), E, ("tag",)),
    ("sweep scheduler", _sweep(scheduler="threads"), E, ("unknown scheduler",)),
    ("sweep analyze_kwargs list", _sweep(analyze_kwargs=[1]), E, ("analyze_kwargs",)),
    ("sweep analyze_kwargs unknown", _sweep(analyze_kwargs={"rtl": 1e-9}), E,
     ("unknown analyze() keyword 'rtl'",)),
    ("sweep analyze_kwargs bad rtol", _sweep(analyze_kwargs={"rtol": "x"}), E, ("rtol",)),
    ("sweep builder returns None", _sweep(builder=lambda p: None), E,
     ("builder must return",)),
    ("sweep builder returns strings", _sweep(builder=lambda p: ("a", "b", [0])), E,
     ("builder returned", "J_C")),
    ("sweep builder returns complex", _sweep(
        builder=lambda p: (np.zeros((len(p), 0, 2)), np.tile(np.eye(2), (len(p), 1, 1)) + 1j,
                           [0, 1])), E, ("J_T", "complex")),
    ("sweep builder wrong batch", _sweep(
        builder=lambda p: (np.zeros((1, 0, 2)), np.tile(np.eye(2), (1, 1, 1)), [0, 1])), E,
     ("c = 3 points",)),
    ("sweep result unknown index", lambda: _result()["nope"], E, ("unknown index 'nope'",)),
    ("sweep best mode", lambda: _result().best("measure", mode="avg"), E, ("unknown mode",)),
    ("mechanism_builder over", lambda: sweep.mechanism_builder("five-bar", over="xyz"), E,
     ("unknown over",)),
    ("mechanism_builder source int", lambda: sweep.mechanism_builder(5), E, ("source",)),
    ("mechanism_builder tol string", lambda: sweep.mechanism_builder("five-bar", tol="1"), E,
     ("tol",)),
    ("mechanism_builder max_iter 1.5", lambda: sweep.mechanism_builder("five-bar", max_iter=1.5),
     E, ("max_iter",)),
    ("mechanism_builder dedicated", lambda: sweep.mechanism_builder("3rpr-fig7"), E,
     ("dedicated formulation",)),
    ("synthesize maxiter string", lambda: sweep.synthesize(lambda p: None, [(0, 1)],
                                                          np.ones((2, 2)), maxiter="3"), E,
     ("maxiter",)),
    ("synthesize bounds reversed", lambda: sweep.synthesize(lambda p: None, [(1, 0)],
                                                           np.ones((2, 2))), E, ("low < high",)),
    ("synthesize seed string", lambda: sweep.synthesize(lambda p: None, [(0, 1)],
                                                       np.ones((2, 2)), seed="0"), E, ("seed",)),
]
