"""hydroarm.jit holds every Numba option of the package: each compiled function takes its
decorator from there, and the private option ``_nrt=False`` still does what the kernels rely on
(no reference counting; allocation refused) in the installed Numba release."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import numba
import numpy as np
import pytest

import hydroarm
from hydroarm.jit import KERNEL_OPTIONS, OPTIONS, VIEW_OPTIONS

SRC = Path(hydroarm.__file__).parent
#: a Numba decorator or option written anywhere but hydroarm/jit.py
DECORATOR = re.compile(r"\bnjit\b|\bnumba\.jit\b|\bnb\.jit\b|\b_nrt\b|@numba\.|@nb\.")
#: a module compiled with the decorators of hydroarm.jit
USES_JIT = re.compile(r"^\s*from hydroarm\.jit import", re.MULTILINE)
#: a function decorated at module level with one of its decorators
DECORATED = re.compile(r"^@(?:jit|kernel|views)\n", re.MULTILINE)


def _uncached(options: dict) -> dict:
    return {k: v for k, v in options.items() if k != "cache"}


def _module(path: Path) -> str:
    return ".".join(("hydroarm", *path.relative_to(SRC).with_suffix("").parts))


def test_numba_is_configured_in_hydroarm_jit_only():
    found = [
        f"{p.relative_to(SRC)}:{n}: {line.strip()}"
        for p in sorted(SRC.rglob("*.py"))
        if p.name != "jit.py"
        for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if DECORATOR.search(line)
    ]
    assert not found, "Numba decorators or options outside hydroarm/jit.py:\n" + "\n".join(found)


def test_every_compiled_function_has_the_options_of_hydroarm_jit():
    from hydroarm.hydro import drag_coefficient
    from hydroarm.sensors import gripper

    texts = {p: p.read_text(encoding="utf-8") for p in sorted(SRC.rglob("*.py"))}
    modules = [_module(p) for p, text in texts.items() if USES_JIT.search(text)]
    assert len(modules) >= 12, modules  # the kernels' modules, drag_coefficient, gripper
    decorated = sum(len(DECORATED.findall(text)) for text in texts.values())
    found = {}
    for name in modules:
        for obj in vars(importlib.import_module(name)).values():
            if isinstance(obj, numba.core.dispatcher.Dispatcher):
                found[obj.py_func.__qualname__, obj.py_func.__module__] = obj
    lazy = [drag_coefficient.cd_speed, gripper._kernel()]  # compiled on first use
    for obj in lazy:
        found[obj.py_func.__qualname__, obj.py_func.__module__] = obj
    assert len(found) == decorated + len(lazy), sorted(found)  # every one of them is checked
    want = {
        "jit": numba.njit(**_uncached(OPTIONS))(lambda: None).targetoptions,
        "kernel": numba.njit(**_uncached(KERNEL_OPTIONS))(lambda: None).targetoptions,
        "views": numba.njit(**_uncached(VIEW_OPTIONS))(lambda: None).targetoptions,
    }
    assert want["kernel"]["_nrt"] is False and "_nrt" not in want["jit"]
    kinds = {key: [k for k, o in want.items() if f.targetoptions == o] for key, f in found.items()}
    assert all(len(k) == 1 for k in kinds.values()), {k: v for k, v in kinds.items() if len(v) != 1}
    assert sum(k == ["kernel"] for k in kinds.values()) >= 30  # most of them are kernels
    assert kinds["_cd_speed", "hydroarm.hydro.drag_coefficient"] == ["kernel"]
    assert kinds["_grip_steps", "hydroarm.sensors.gripper"] == ["jit"]  # it allocates
    assert kinds["aba_packed", "hydroarm.plant.packed"] == ["jit"]
    assert kinds["arm_model", "hydroarm.dynamics.arrays"] == ["views"]  # inlined into callers


def _inner(a, out):
    out[0] += a[0]


def _allocates(n):
    scratch = np.zeros(n)
    scratch[0] = 1.0
    return scratch[0]


def _returns_new_array(a):
    return a + 1.0


def _without_nrt(fn, *args):
    """``fn`` compiled with KERNEL_OPTIONS (no cache, so that its LLVM IR can be read) and
    called on ``args``: (the dispatcher, the result), or a test failure that says what changed
    in Numba and what to do."""
    compiled = numba.njit(**_uncached(KERNEL_OPTIONS))(fn)
    try:
        return compiled, compiled(*args)
    except KeyError as exc:  # numba.core.options: "Unrecognized options: {'_nrt'} ..."
        pytest.fail(
            f"Numba {numba.__version__} no longer accepts the private option _nrt "
            f"({exc}). It is set in src/hydroarm/jit.py (KERNEL_OPTIONS) only: remove it "
            "there (the kernels stay correct, they then count references again and run "
            "slower, see that module's docstring) or cap numba in pyproject.toml below "
            "this release until an equivalent option is found."
        )


def test_kernel_option_turns_off_reference_counting():
    """A kernel passing array views to a call does no NRT_incref/decref; the same code with
    the jit options does (so the probe can see reference counting)."""
    inner_k = numba.njit(**_uncached(KERNEL_OPTIONS))(_inner)
    inner_j = numba.njit(**_uncached(OPTIONS))(_inner)

    def outer(inner):
        def views(a, out):
            for k in range(a.shape[0] - 1):
                inner(a[k:], out)

        return views

    a, acc = np.arange(4.0), np.zeros(1)
    out_k, _ = _without_nrt(outer(inner_k), a, acc)
    out_j = numba.njit(**_uncached(OPTIONS))(outer(inner_j))
    out_j(a, acc)
    assert acc[0] == 2 * (0.0 + 1.0 + 2.0)
    counted = out_j.inspect_llvm(out_j.signatures[0]).count("NRT_incref")
    assert counted > 0, "the probe no longer sees Numba's reference counting: update this test"
    ir = out_k.inspect_llvm(out_k.signatures[0])
    assert "NRT_" not in ir, (
        f"Numba {numba.__version__} accepts _nrt=False but still emits reference counting "
        f"({ir.count('NRT_incref')} NRT_incref): the option hydroarm/jit.py's KERNEL_OPTIONS "
        "sets has changed meaning. The kernels stay correct but lose its speed; find the "
        "release's way to compile without the runtime, or cap numba in pyproject.toml."
    )


def test_kernel_option_refuses_to_allocate():
    """What makes ``_nrt=False`` safe: a kernel that would allocate or return a new array
    does not compile (with the jit options the same code runs)."""
    assert numba.njit(**_uncached(OPTIONS))(_allocates)(2) == 1.0
    assert numba.njit(**_uncached(OPTIONS))(_returns_new_array)(np.zeros(2)).tolist() == [1, 1]
    refused = "returning of array passed|NRT required"  # numba's messages for either
    with pytest.raises(numba.core.errors.NumbaError, match=refused):
        _without_nrt(_allocates, 2)
    with pytest.raises(numba.core.errors.NumbaError, match=refused):
        _without_nrt(_returns_new_array, np.zeros(2))


def _compiled_functions() -> dict[Path, list]:
    """Every module's functions decorated with hydroarm.jit's decorators (ast nodes)."""
    import ast

    found = {}
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if not USES_JIT.search(text):
            continue
        found[path] = [
            node
            for node in ast.walk(ast.parse(text))
            if isinstance(node, ast.FunctionDef)
            and any(
                isinstance(d, ast.Name) and d.id in ("jit", "kernel", "views")
                for d in node.decorator_list
            )  # fmt: skip
        ]
    return found


#: the kernels the loop and the post-processing (and the handle) share: the per-state plant, the
#: algorithms, the fluid stage
SHARED = {
    "inverse_state", "forward_state", "external_wrenches", "wet_inertia_state",
    "kinematics_pass", "rnea_forces", "rnea_state", "aba_passes", "aba_state", "crba_core",
    "fluid_stage", "fluid_inertia",
}  # fmt: skip


def test_compiled_calls_pass_no_bool_constant_to_a_shared_kernel():
    """A True/False written in a call from compiled code is typed Literal[bool]: Numba compiles
    the callee, and every callee below it, once more for each such constant (the first run
    compiled inverse_state three times and rnea_forces four: benchmarks/README.md, "The first
    hydroarm simulate"). The shared kernels take their flags as bool values (np.bool_(...), a
    comparison, or an argument from Python). (A constant that selects one branch of a small
    entry, as the handle's ``inverse``, compiles only that branch: not a repeat.)"""
    import ast

    functions = _compiled_functions()
    compiled = {f.name for fs in functions.values() for f in fs}
    assert compiled >= SHARED, SHARED - compiled
    found = []
    for path, fs in functions.items():
        for f in fs:
            for call in ast.walk(f):
                if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)):
                    continue
                if call.func.id not in SHARED:
                    continue
                args = [*call.args, *(k.value for k in call.keywords)]
                if any(isinstance(a, ast.Constant) and isinstance(a.value, bool) for a in args):
                    found.append(f"{path.relative_to(SRC)}:{call.lineno}: {call.func.id}(...)")
    assert not found, "bool constants passed to shared kernels:\n" + "\n".join(found)


def test_np_bool_of_a_constant_is_one_bool_signature():
    """The idiom the kernels use for a fixed flag: np.bool_(True) and np.bool_(False) reach a
    compiled callee as one `bool` signature, where the bare constants make two (Literal)."""

    def callee(flag):
        return 1 if flag else 2

    plain = numba.njit(callee)
    literal = numba.njit(callee)

    @numba.njit
    def caller():
        return plain(np.bool_(True)) + plain(np.bool_(False)) + literal(True) + literal(False)

    assert caller() == 6
    assert [str(s) for s in plain.signatures] == ["(bool,)"]
    assert len(literal.signatures) == 2
