"""The error hierarchy (hydroarm/errors.py) and two rules about the package's source:

- every ``raise`` in src/hydroarm raises a class from hydroarm.errors, except the protocol
  errors listed in ``exemption`` below (each tied to the function it is raised in);
- no module uses a private name (``_x``) of a module outside its own package.

Both rules are checked on the source with ``ast``; each checker is also run on small
made-up sources to show that it fails where it should.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import importlib.util
import inspect
import re
from pathlib import Path

import pytest

import hydroarm
import hydroarm.errors as errors

SRC = Path(hydroarm.__file__).parent
MODULE_FILES = sorted(SRC.rglob("*.py"))
DOCS = Path(__file__).resolve().parents[1] / "docs"


def module_name(path: Path) -> str:
    """hydroarm.x.y for src/hydroarm/x/y.py (hydroarm.x for x/__init__.py)."""
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def package_of(module: str, path: Path | None = None) -> str:
    """The package a module belongs to: itself for a package, else its parent."""
    is_package = path.name == "__init__.py" if path is not None else _is_package(module)
    return module if is_package else module.rpartition(".")[0]


def _is_package(module: str) -> bool:
    spec = importlib.util.find_spec(module)
    return spec is not None and spec.submodule_search_locations is not None


# -------------------------------------------------------------------------------------
# Rule 1: every raise uses a class from errors.py

#: Exceptions that are protocols of Python or a library rather than hydroarm's errors:
#: (class name, what the enclosing function must be).
PROTOCOL_METHODS = {
    "AttributeError": {"__getattr__", "__getattribute__", "__setattr__", "__delattr__"},
    "KeyError": {"__getitem__", "__delitem__", "__missing__"},
    "StopIteration": {"__next__"},
}
#: Decorators that make a function a pydantic validator.
VALIDATOR_DECORATORS = {"field_validator", "model_validator", "validator", "root_validator"}
#: Annotated[...] markers whose first argument is a pydantic validator function.
VALIDATOR_WRAPPERS = {"BeforeValidator", "AfterValidator", "PlainValidator", "WrapValidator"}
#: What pydantic turns into a ValidationError inside a validator.
VALIDATOR_ERRORS = {"ValueError", "AssertionError", "PydanticCustomError"}


def _name_of(node: ast.expr) -> str | None:
    """``a.b.c`` for a Name/Attribute chain, else None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _name_of(node.value)
        return None if base is None else f"{base}.{node.attr}"
    return None


def _decorator_names(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> set[str]:
    out = set()
    for d in fn.decorator_list:
        name = _name_of(d.func if isinstance(d, ast.Call) else d)
        if name:
            out.add(name.rpartition(".")[2])
    return out


class RaiseChecker(ast.NodeVisitor):
    """Collects ``(line, function path, raised expression, handler types)`` for every raise
    that is not exempt by its syntax alone (bare re-raise, re-raise of the caught name)."""

    def __init__(self, tree: ast.Module):
        self.functions: list[ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef] = []
        self.handlers: list[ast.ExceptHandler] = []
        self.raises: list[tuple[int, list, ast.expr, list[ast.ExceptHandler]]] = []
        self.validators: set[str] = set()  # functions wrapped by BeforeValidator(...) etc.
        self.json_defaults: set[str] = set()  # functions passed as json.dump(s)(default=...)
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                callee = _name_of(node.func) or ""
                short = callee.rpartition(".")[2]
                if short in VALIDATOR_WRAPPERS and node.args:
                    self.validators.add(_name_of(node.args[0]) or "")
                if callee in ("json.dump", "json.dumps"):
                    for kw in node.keywords:
                        if kw.arg == "default":
                            self.json_defaults.add(_name_of(kw.value) or "")
        self.visit(tree)

    def _scoped(self, node):
        self.functions.append(node)
        self.generic_visit(node)
        self.functions.pop()

    def visit_FunctionDef(self, node):  # noqa: N802 (ast.NodeVisitor's names)
        self._scoped(node)

    def visit_AsyncFunctionDef(self, node):  # noqa: N802
        self._scoped(node)

    def visit_ClassDef(self, node):  # noqa: N802
        self._scoped(node)

    def visit_ExceptHandler(self, node: ast.ExceptHandler):  # noqa: N802
        self.handlers.append(node)
        self.generic_visit(node)
        self.handlers.pop()

    def visit_Raise(self, node: ast.Raise):  # noqa: N802
        if node.exc is None:
            return  # bare re-raise
        caught = {h.name for h in self.handlers if h.name}
        if isinstance(node.exc, ast.Name) and node.exc.id in caught:
            return  # re-raise of the caught exception
        self.raises.append((node.lineno, list(self.functions), node.exc, list(self.handlers)))


def _local_import(scopes: list, name: str) -> tuple[str, str] | None:
    """(module, attribute) if ``name`` is bound by a ``from hydroarm… import`` inside one of
    the enclosing functions."""
    for scope in reversed(scopes):
        for node in ast.walk(scope):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:
                    if (alias.asname or alias.name) == name:
                        return node.module, alias.name
    return None


def _resolve(module, scopes: list, dotted: str):
    """The object ``dotted`` names where it is raised (module globals or a local import)."""
    head, _, rest = dotted.partition(".")
    local = _local_import(scopes, head)
    if local is not None:
        obj = getattr(importlib.import_module(local[0]), local[1])
    elif hasattr(module, head):
        obj = getattr(module, head)
    else:
        return None
    for part in rest.split(".") if rest else ():
        obj = getattr(obj, part, None)
    return obj


def _is_error_class(obj) -> bool:
    """A class of hydroarm.errors that says what went wrong: not the bare base, not private."""
    return (
        inspect.isclass(obj)
        and issubclass(obj, BaseException)
        and obj.__module__ == "hydroarm.errors"
        and obj is not errors.HydroarmError
        and not obj.__name__.startswith("_")
    )


def _factory_returns_errors(fn: ast.FunctionDef, module, scopes: list) -> bool:
    """Whether every ``return`` of ``fn`` builds a class of errors.py (an error factory such
    as ``def bad(what): return InputError(...)``)."""
    returns = [n for n in ast.walk(fn) if isinstance(n, ast.Return)]
    if not returns:
        return False
    for r in returns:
        if not isinstance(r.value, ast.Call):
            return False
        name = _name_of(r.value.func)
        if name is None or not _is_error_class(_resolve(module, [*scopes, fn], name)):
            return False
    return True


def _parameter_makes(scopes: list, name: str) -> str | None:
    """The class a parameter ``name`` of the enclosing function makes, by its annotation:
    ``type[X]`` or ``Callable[..., X]`` give ``X``."""
    fn = next((s for s in reversed(scopes) if not isinstance(s, ast.ClassDef)), None)
    if fn is None:
        return None
    args = fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs
    ann = next((a.annotation for a in args if a.arg == name), None)
    if not isinstance(ann, ast.Subscript):
        return None
    kind = (_name_of(ann.value) or "").rpartition(".")[2]
    if kind == "type":
        return _name_of(ann.slice)
    if kind == "Callable" and isinstance(ann.slice, ast.Tuple) and len(ann.slice.elts) == 2:
        return _name_of(ann.slice.elts[1])
    return None


def _find_function(tree: ast.Module, scopes: list, name: str) -> ast.FunctionDef | None:
    """The function ``name`` defined in an enclosing function or at module level."""
    for scope in [*reversed(scopes), tree]:
        for node in scope.body:
            if isinstance(node, ast.FunctionDef) and node.name == name:
                return node
    return None


def exemption(
    module_name_: str, path: str, scopes: list, raised: str, handlers: list, checker
) -> str | None:
    """Why a raise of ``raised`` (a class name as written) is allowed here, or None."""
    fn = next((s for s in reversed(scopes) if not isinstance(s, ast.ClassDef)), None)
    fn_name = fn.name if fn is not None else ""
    short = raised.rpartition(".")[2]
    if short == "NotImplementedError":
        return "abstract method"
    if fn_name in PROTOCOL_METHODS.get(short, ()):
        return f"{short} in {fn_name}"
    validator = fn is not None and (
        bool(_decorator_names(fn) & VALIDATOR_DECORATORS) or fn_name in checker.validators
    )
    if short in VALIDATOR_ERRORS and validator:
        return "pydantic validator"
    if short == "TypeError" and fn_name in checker.json_defaults:
        return "json.dumps default="
    if short == "OSError":
        for h in handlers:
            types = h.type.elts if isinstance(h.type, ast.Tuple) else [h.type]
            if any(_name_of(t) == "OSError" for t in types if t is not None):
                return "the caught OSError, with the path"
    if raised.startswith("click.") and module_name_.startswith("hydroarm.cli."):
        return "click's usage errors (the root group prints them)"
    return None


def bad_raises(source: str, module_name_: str, module=None) -> list[str]:
    """``file:line: function: what`` for each raise in ``source`` that breaks rule 1."""
    tree = ast.parse(source)
    checker = RaiseChecker(tree)
    if module is None:
        module = importlib.import_module(module_name_)
    out = []
    for line, scopes, exc, handlers in checker.raises:
        path = ".".join(s.name for s in scopes)
        where = f"{module_name_}:{line}: {path or '<module>'}"
        call = exc.func if isinstance(exc, ast.Call) else exc
        raised = _name_of(call)
        if raised is None:
            out.append(f"{where}: raises {ast.unparse(exc)!r}, not a class")
            continue
        if exemption(module_name_, path, scopes, raised, handlers, checker):
            continue
        obj = _resolve(module, scopes, raised)
        if _is_error_class(obj):
            continue
        if isinstance(call, ast.Name) and isinstance(exc, ast.Call):
            fn = _find_function(tree, scopes, call.id)
            if fn is not None and _factory_returns_errors(fn, module, scopes):
                continue
            made = _parameter_makes(scopes, call.id)
            if made is not None and _is_error_class(_resolve(module, scopes, made)):
                continue
        out.append(f"{where}: raises {raised}")
    return out


@pytest.mark.parametrize("path", MODULE_FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_every_raise_uses_a_class_from_errors_py(path):
    problems = bad_raises(path.read_text(encoding="utf-8"), module_name(path))
    assert not problems, "\n".join(problems)


def _check(source: str) -> list[str]:
    """bad_raises on a made-up module with the names real modules use."""
    import types

    mod = types.ModuleType("hydroarm.fake")
    mod.InputError = errors.InputError
    mod.HydroarmError = errors.HydroarmError
    mod.NumericalError = errors.NumericalError
    mod.SimulationError = errors.DivergenceError
    return bad_raises(source, "hydroarm.fake", mod)


def test_raise_checker_fails_where_it_should():
    bad = {
        "def f():\n    raise ValueError('x')\n": "ValueError",
        "def f():\n    raise RuntimeError\n": "RuntimeError",
        "def f():\n    raise HydroarmError('x')\n": "HydroarmError",
        "def f():\n    raise AttributeError('x')\n": "AttributeError",
        "def f(d):\n    raise KeyError('x')\n": "KeyError",
        "def f():\n    raise TypeError('x')\n": "TypeError",
        # a validator error outside a validator, and a decorator that is not one
        "def g(v):\n    raise ValueError(v)\n\nX = Annotated[int, Field(gt=0)]\n": "ValueError",
        "@functools.cache\ndef f(v):\n    raise ValueError(v)\n": "ValueError",
        # a TypeError in a function that is not json's default hook
        "def d(x):\n    raise TypeError\n\ndef e(x):\n    return json.dumps(x, indent=d)\n": "Type",
        # OSError outside an OSError handler; click outside hydroarm.cli
        "def f():\n    raise OSError('x')\n": "OSError",
        "def f():\n    raise click.BadParameter('x')\n": "click.BadParameter",
        # a factory that returns something else than an error of errors.py
        "def f():\n    def bad():\n        return ValueError('x')\n    raise bad()\n": "bad",
        "def f(e):\n    raise e\n": "e",
        "def f(e: Callable[[str], ValueError]):\n    raise e('x')\n": "e",
        "def f(e: type[HydroarmError]):\n    raise e('x')\n": "e",
        "raise ValueError('x')\n": "ValueError",
    }
    for source, what in bad.items():
        found = _check(source)
        assert len(found) == 1 and what in found[0], (source, found)


def test_raise_checker_allows_the_exemptions():
    ok = [
        "def f():\n    raise InputError('x')\n",
        "def f():\n    raise SimulationError('x', None)\n",  # an alias of an errors.py class
        "def f():\n    from hydroarm.errors import ModelError\n    raise ModelError(['x'])\n",
        "def f():\n    try:\n        g()\n    except ValueError:\n        raise\n",
        "def f():\n    try:\n        g()\n    except ValueError as e:\n        raise e\n",
        "def f():\n    try:\n        g()\n    except OSError as e:\n"
        "        raise OSError(e.errno, 'x')\n",
        "class A:\n    def __getattr__(self, k):\n        raise AttributeError(k)\n",
        "class A:\n    def __getitem__(self, k):\n        raise KeyError(k)\n",
        "class A:\n    def run(self):\n        raise NotImplementedError\n",
        "class M:\n    @field_validator('x')\n    def _v(cls, v):\n        raise ValueError(v)\n",
        "class M:\n    @model_validator(mode='after')\n    def _v(self):\n"
        "        raise ValueError\n",
        "def _v(v):\n    raise ValueError(v)\n\nX = Annotated[int, AfterValidator(_v)]\n",
        "def d(x):\n    raise TypeError\n\ndef e(x):\n    return json.dumps(x, default=d)\n",
        "def f():\n    def bad(w):\n        return InputError(w)\n    raise bad('x')\n",
        "def f(e: Callable[[list[str], str], InputError]):\n    raise e(['x'], 'f')\n",
        "def f(e: type[NumericalError]):\n    raise e('x')\n",
    ]
    for source in ok:
        assert _check(source) == [], source
    click_source = "def f():\n    raise click.BadParameter('x')\n"
    assert bad_raises(click_source, "hydroarm.cli.fake", object()) == []


# -------------------------------------------------------------------------------------
# Rule 2: no private names across packages


def _private_owner(module: str) -> str | None:
    """The package a private module belongs to (``hydroarm._lazy`` → ``hydroarm``), or None
    if no part of the dotted path is private."""
    parts = module.split(".")
    for i, p in enumerate(parts):
        if _private(p):
            return ".".join(parts[:i])
    return None


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _within(importer_package: str, owner: str) -> bool:
    return importer_package == owner or importer_package.startswith(owner + ".")


def private_uses(source: str, module_name_: str, is_package: bool = False) -> list[str]:
    """``module:line: what`` for each private name of another package the source uses:
    ``from m import _x``, ``import m._x``, ``from m._x import y`` and ``m._x`` on an imported
    hydroarm module ``m``. A private name belongs to the package of the module that defines
    it, a private module to its package; both may be used anywhere inside that package."""
    tree = ast.parse(source)
    mine = module_name_ if is_package else module_name_.rpartition(".")[0]
    out = []
    modules: dict[str, str] = {}  # local name -> hydroarm module it is bound to
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                parts = mine.split(".")
                base = parts[: len(parts) - node.level + 1]
                src = ".".join(base + ([node.module] if node.module else []))
            else:
                src = node.module or ""
            if src.split(".")[0] != "hydroarm":
                continue
            for alias in node.names:
                full = f"{src}.{alias.name}"
                if _is_module(full):
                    modules[alias.asname or alias.name] = full
                    owner = _private_owner(full)
                elif _private(alias.name):
                    owner = package_of(src)
                else:
                    owner = _private_owner(src)
                if owner is not None and not _within(mine, owner):
                    out.append(f"{module_name_}:{node.lineno}: from {src} import {alias.name}")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] != "hydroarm":
                    continue
                if alias.asname:
                    modules[alias.asname] = alias.name
                owner = _private_owner(alias.name)
                if owner is not None and not _within(mine, owner):
                    out.append(f"{module_name_}:{node.lineno}: import {alias.name}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            base = _name_of(node.value)
            if base in modules and not _within(mine, package_of(modules[base])):
                out.append(f"{module_name_}:{node.lineno}: {base}.{node.attr}")
    return out


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ImportError:  # the parent is a module, not a package
        return False


@pytest.mark.parametrize("path", MODULE_FILES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_private_names_across_packages(path):
    found = private_uses(
        path.read_text(encoding="utf-8"), module_name(path), path.name == "__init__.py"
    )
    assert not found, "\n".join(found)


def test_private_name_checker_fails_where_it_should():
    sim = "hydroarm.sim.simulate"
    for source in (
        "from hydroarm.kinematics.fk import _x\n",
        "def f():\n    from hydroarm.plant.api import _y\n",
        "from hydroarm.kinematics import fk\nfk._x\n",
        "import hydroarm.kinematics.fk as fk\nfk._x\n",
        "from ..kinematics.fk import _x\n",
        "from hydroarm.model._lazy import f\n",  # a private module of another package
        "import hydroarm.model._lazy\n",
    ):
        assert len(private_uses(source, sim)) == 1, source
    # public names and modules of other packages; private ones inside their own package, or
    # of a parent package
    for source, where in (
        ("from hydroarm.kinematics import fk\nfk.chain_frames\n", sim),
        ("from hydroarm.kinematics.fk import _x\n", "hydroarm.kinematics.jacobian"),
        ("from .fk import _x\n", "hydroarm.kinematics.jacobian"),
        ("from hydroarm._lazy import lazy_attributes\n", "hydroarm.model.loader"),
        ("from hydroarm import __version__\n", "hydroarm.cli.core"),
    ):
        assert private_uses(source, where) == [], source
    assert private_uses("from hydroarm.sim import _x\n", "hydroarm.sim", True) == []


# -------------------------------------------------------------------------------------
# The hierarchy, as documented

TREE_LINE = re.compile(r"^[ │├└─]*(?P<name>[A-Z]\w+)(?: \((?P<base>\w+)\))?")


def documented_tree() -> dict[str, tuple[str | None, str | None]]:
    """{class: (its parent in the drawing, the builtin base in parentheses)} from the drawing
    in errors.py's docstring (the indented block after ``::``)."""
    lines = (errors.__doc__ or "").split("::", 1)[1].splitlines()[1:]
    parents: dict[str, tuple[str | None, str | None]] = {}
    stack: list[tuple[int, str]] = []
    for line in lines:
        if line and not line[0].isspace():
            break  # the end of the drawing
        m = TREE_LINE.match(line)
        if m is None:
            continue  # blank, or a description's second line
        depth = m.start("name")
        while stack and stack[-1][0] >= depth:
            stack.pop()
        parents[m["name"]] = (stack[-1][1] if stack else None, m["base"])
        stack.append((depth, m["name"]))
    return parents


def public_classes() -> dict[str, type]:
    return {
        name: obj
        for name, obj in vars(errors).items()
        if inspect.isclass(obj) and obj.__module__ == errors.__name__ and not name.startswith("_")
    }


def test_the_hierarchy_is_as_documented():
    tree = documented_tree()
    classes = public_classes()
    assert set(tree) == set(classes)
    for name, (parent, builtin) in tree.items():
        cls = classes[name]
        ancestors = [b for b in cls.__mro__[1:] if b.__module__ == errors.__name__]
        public = [b for b in ancestors if not b.__name__.startswith("_")]
        assert (public[0].__name__ if public else None) == parent, name
        if builtin is not None:
            assert issubclass(cls, getattr(builtins, builtin)), name
    assert tree["InputError"] == ("HydroarmError", "ValueError")
    assert tree["NumericalError"] == ("HydroarmError", "ArithmeticError")
    assert tree["DivergenceError"] == ("NumericalError", None)
    assert tree["GripScenarioError"] == ("ScenarioError", None)
    assert tree["ReynoldsRangeWarning"] == (None, "UserWarning")


def test_every_error_class_is_in_docs_errors_md():
    text = (DOCS / "errors.md").read_text(encoding="utf-8")
    for name in public_classes():
        assert f"`{name}`" in text, name
    readme = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    assert "docs/errors.md" in readme


def test_what_each_error_carries():
    e = errors.ModelError(["links[0].mass: must be > 0", "joints: missing"], "arm.toml")
    assert e.problems == ["links[0].mass: must be > 0", "joints: missing"]
    assert e.source == "arm.toml"
    assert str(e) == "arm.toml: links[0].mass: must be > 0\narm.toml: joints: missing"
    s = errors.ScenarioError(["duration: must be > 0"])
    assert s.source is None and str(s) == "duration: must be > 0"
    assert errors.UnreachableError("far", distance=0.25).distance == 0.25
    assert errors.UnreachableError("limits").distance is None
    marker = object()
    d = errors.DivergenceError("diverged at t = 1 s", marker)
    assert d.result is marker and isinstance(d, errors.NumericalError | ArithmeticError)
    assert errors.DivergenceError("x").result is None
    for cls in (errors.ModelError, errors.ScenarioError, errors.GripScenarioError):
        assert issubclass(cls, errors.InputError) and issubclass(cls, ValueError)
    for cls in (errors.TrajectoryError, errors.UnreachableError):
        assert issubclass(cls, errors.InputError)
    assert not issubclass(errors.NumericalError, ValueError)


@pytest.mark.parametrize(
    "module, name, cls",
    [
        ("hydroarm", "HydroarmError", errors.HydroarmError),
        ("hydroarm", "ModelError", errors.ModelError),
        ("hydroarm", "UnreachableError", errors.UnreachableError),
        ("hydroarm.validation", "InputError", errors.InputError),
        ("hydroarm.sim.scenario", "ScenarioError", errors.ScenarioError),
        ("hydroarm.sensors.grip_scenario", "GripScenarioError", errors.GripScenarioError),
        ("hydroarm.trajectory.base", "TrajectoryError", errors.TrajectoryError),
        ("hydroarm.kinematics.ik", "UnreachableError", errors.UnreachableError),
        ("hydroarm.sim.simulate", "SimulationError", errors.DivergenceError),
        ("hydroarm.hydro.drag_coefficient", "ReynoldsRangeWarning", errors.ReynoldsRangeWarning),
    ],
)
def test_the_old_import_paths_still_work(module, name, cls):
    assert getattr(importlib.import_module(module), name) is cls


# -------------------------------------------------------------------------------------
# Numerical failure against bad input


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_a_non_finite_state_is_bad_input_a_non_finite_result_a_numerical_error():
    import numpy as np

    seed = hydroarm.load_model("seed")
    z = np.zeros(seed.dof)
    with pytest.raises(errors.InputError, match="finite"):
        hydroarm.inverse_dynamics(seed, [np.nan, 0.0, 0.0], z, z)
    with pytest.raises(errors.NumericalError, match="non-finite result") as info:
        hydroarm.inverse_dynamics(seed, z, z, [1e308, 1e308, 1e308])
    assert not isinstance(info.value, errors.InputError)
    with pytest.raises(errors.NumericalError, match="non-finite result at sample 1"):
        hydroarm.forward_dynamics(seed, [z, z], [z, z], [z, [1e308, -1e308, 1e308]])
    with pytest.raises(errors.NumericalError, match="non-finite tau"):
        hydroarm.inverse_dynamics_details(seed, z, z, [1e308, 1e308, 1e308])


def test_model_link_index_is_bad_input():
    seed = hydroarm.load_model("seed")
    with pytest.raises(errors.InputError, match="no link named 'nope'"):
        seed.link_index("nope")
    with pytest.raises(errors.InputError, match="out of range"):
        seed.link_index(7)


def test_an_adaptive_run_whose_dynamics_fail_ends_as_a_divergence(monkeypatch):
    """A NumericalError inside solve_ivp's right-hand side (an overflowed trial step) ends the
    run as a DivergenceError with the samples computed up to then, not as an error of the
    dynamics API."""
    import numpy as np

    import hydroarm.plant.api as api
    from hydroarm.sim.simulate import simulate

    real = api.forward_dynamics

    def failing(model, q, qd, tau, **kw):
        if np.ndim(kw.get("t", 0.0)) == 0 and kw.get("t", 0.0) > 0.05:  # the integrator's calls
            raise errors.NumericalError("the dynamics produced a non-finite result")
        return real(model, q, qd, tau, **kw)

    monkeypatch.setattr(api, "forward_dynamics", failing)
    sc = hydroarm.load_scenario("seed", overrides=["integrator=adaptive", "duration=0.2"])
    with pytest.raises(errors.DivergenceError, match="a non-finite state") as info:
        simulate(sc)
    part = info.value.result
    assert part is not None and not part.complete
    assert 0.0 < part.t[-1] <= 0.05 + 1e-12 and np.all(np.isfinite(part.q))


# -------------------------------------------------------------------------------------
# The command line: one line per problem


def _cli(*args: str):
    from click.testing import CliRunner

    from hydroarm.cli import cli

    return CliRunner().invoke(cli, list(args))


def test_the_cli_prints_one_line_per_scenario_problem(tmp_path):
    r = _cli("simulate", "--out", str(tmp_path), "--set", "duration=-1", "--set", "dt=-1")
    assert r.exit_code == 1
    lines = r.stderr.splitlines()
    assert len(lines) == 3
    assert lines[0] == "hydroarm: error: builtin:seed:"
    assert lines[1].startswith("  duration: ")
    assert lines[2].startswith("  dt: ")
    doc = (DOCS / "errors.md").read_text(encoding="utf-8")
    assert "\n".join(f"  {line}" for line in lines) + "\n" in doc  # the example in docs/errors.md
    r = _cli("simulate", "--out", str(tmp_path), "--set", "duration=-1")
    assert r.stderr == (
        "hydroarm: error: builtin:seed: duration: Input should be greater than 0 (got -1) "
        "(from --set duration=-1)\n"
    )


def test_the_cli_prints_a_numerical_failure_in_one_line():
    r = _cli("dynamics", "seed", "--q", "0,0,0", "--qdd", "1e308,1e308,1e308")
    assert r.exit_code == 1
    assert r.stderr == (
        "hydroarm: error: the dynamics produced a non-finite result (check the model and state)\n"
    )


def test_error_lines_for_each_class():
    from hydroarm.cli.core import MAX_PROBLEM_LINES, error_lines

    many = errors.ModelError([f"links[{k}].mass: must be >= 0" for k in range(25)], "a.toml")
    lines = error_lines(many)
    assert len(lines) == 1 + MAX_PROBLEM_LINES + 1
    assert lines[0] == "a.toml:"
    assert lines[1] == "  links[0].mass: must be >= 0"
    assert lines[-1] == "  5 more problems; run 'hydroarm model check a.toml' for all of them"
    grip = errors.GripScenarioError(["readout.bitz: unknown key", "controller: bad"], "g.toml")
    assert error_lines(grip) == ["g.toml:", "  readout.bitz: unknown key", "  controller: bad"]
    assert error_lines(errors.GripScenarioError(["controller: bad"], "g.toml")) == [
        "g.toml: controller: bad"
    ]
    assert error_lines(errors.ScenarioError([], "s.toml")) == ["s.toml: invalid scenario"]
    assert error_lines(errors.ScenarioError(["a: x", "b: y"])) == [
        "invalid scenario:",
        "  a: x",
        "  b: y",
    ]
    # a message of several lines (problems): one a line, the first after the prefix
    assert error_lines(errors.InputError("Environment.density: bad\nEnvironment.drag: bad")) == [
        "Environment.density: bad",
        "  Environment.drag: bad",
    ]
    for exc in (
        errors.InputError("q[1] is nan (joint 2): states must be finite"),
        errors.TrajectoryError("tf must be > 0 s, got 0"),
        errors.UnreachableError("target is 0.25 m beyond the reach", distance=0.25),
        errors.NumericalError("the dynamics produced a non-finite result"),
        errors.DivergenceError("scenario 'seed' diverged at t = 0.06 s", None),
        OSError(28, "No space left on device", "out.npz"),
    ):
        (line,) = error_lines(exc)
        assert line and "\n" not in line
    assert error_lines(OSError(28, "No space left on device", "x.npz")) == [
        "x.npz: No space left on device"
    ]


def test_the_errors_a_user_catches_are_at_the_top_level():
    import hydroarm

    for name in ("HydroarmError", "InputError", "ModelError", "ScenarioError"):
        assert getattr(hydroarm, name) is getattr(errors, name)
    assert hydroarm.NumericalError is errors.NumericalError
    assert hydroarm.DivergenceError is errors.DivergenceError
    assert {"InputError", "NumericalError", "DivergenceError"} <= set(hydroarm.__all__)
