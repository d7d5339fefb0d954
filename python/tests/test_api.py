"""The package's surface: every public name is documented, typed in the stubs with the runtime's
parameters and defaults, and long calls release the GIL."""

import ast
import inspect
import os
import threading
import time

import numpy as np

import tofu_shapes
from tofu_shapes import _native
from conftest import uv_sphere

PKG = os.path.dirname(tofu_shapes.__file__)


def stub_functions():
    """name -> the first definition (the first overload) of each function in the stubs."""
    tree = ast.parse(open(os.path.join(PKG, "_native.pyi")).read())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name not in out:
            out[node.name] = node
        if isinstance(node, ast.ClassDef) and node.name not in out:
            out[node.name] = node
    return out


def stub_params(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args] + [x.arg for x in a.kwonlyargs]
    if a.kwarg is not None:
        names.append(a.kwarg.arg)
    pos = a.posonlyargs + a.args
    defaults = {x.arg: d for x, d in zip(pos[len(pos) - len(a.defaults):], a.defaults)}
    defaults.update({x.arg: d for x, d in zip(a.kwonlyargs, a.kw_defaults) if d is not None})
    return names, {k: ast.literal_eval(v) for k, v in defaults.items()}


def check_signature(name, stub, obj, skip_self=False):
    """The stub's parameters and defaults are the runtime's (library constants through
    _native._DEFAULTS, where inspect shows `...`)."""
    names, defaults = stub_params(stub)
    if skip_self:
        names = names[1:]
    sig = inspect.signature(obj)
    params = [p for p in sig.parameters.values() if p.name != "self"]
    runtime = [p.name for p in params]
    assert names == runtime, f"{name}: stub {names} vs runtime {runtime}"
    for p in params:
        if p.default is not inspect.Parameter.empty:
            assert p.name in defaults, f"{name}: {p.name} has no default in the stub"
            value = p.default
            if value is Ellipsis:  # a library constant: its value is in _DEFAULTS
                value = _native._DEFAULTS[name][p.name]
            assert defaults[p.name] == value, f"{name}: default of {p.name}"


def test_every_public_name_is_documented_and_stubbed():
    stubs = stub_functions()
    assert tofu_shapes.__all__, "nothing exported"
    names = tofu_shapes.__all__ + tofu_shapes.shapes.__all__
    for name in names:
        obj = getattr(tofu_shapes, name, None) or getattr(tofu_shapes.shapes, name)
        assert obj.__doc__ and len(obj.__doc__) > 60, f"{name} has no docstring"
        assert name in stubs, f"{name} is not in _native.pyi"
        assert ast.get_docstring(stubs[name]), f"the stub of {name} has no docstring"
        if isinstance(stubs[name], ast.FunctionDef):
            check_signature(name, stubs[name], obj)
            continue
        # A class: every method of the stub exists, is documented, and has the runtime's
        # signature; every public runtime attribute is in the stub.
        stubbed = set()
        for node in stubs[name].body:
            if isinstance(node, ast.FunctionDef):
                stubbed.add(node.name)
                if node.name == "__init__":
                    check_signature(name, node, obj, skip_self=True)
                    continue
                member = getattr(obj, node.name)
                assert member.__doc__, f"{name}.{node.name} has no docstring"
                if not isinstance(member, property) and callable(member):
                    is_static = isinstance(inspect.getattr_static(obj, node.name), staticmethod)
                    check_signature(f"{name}.{node.name}", node, member, skip_self=not is_static)
            elif isinstance(node, ast.AnnAssign):
                stubbed.add(node.target.id)
        public = {a for a in dir(obj) if not a.startswith("_")}
        assert public <= stubbed, f"{name}: not in the stub: {public - stubbed}"


def test_py_typed_marker():
    assert os.path.exists(os.path.join(PKG, "py.typed"))


def test_long_calls_release_the_gil():
    """While laplace_beltrami runs in a thread, the main thread keeps running Python code: the
    longest pause between two of its steps is a small part of one call's duration. The thread
    repeats the call for at least a second, so that a fast machine still gives a span to measure
    (a single call of about 0.2 s made the test depend on the host's speed)."""
    V, F = uv_sphere(80, 110)  # 8,692 vertices: the Lanczos path
    done = threading.Event()
    seconds = []

    def work():
        t0 = time.perf_counter()
        while not seconds or time.perf_counter() - t0 < 1.0:
            t = time.perf_counter()
            tofu_shapes.laplace_beltrami(V, F, 40)
            seconds.append(time.perf_counter() - t)
        done.set()

    thread = threading.Thread(target=work)
    last = time.perf_counter()
    longest = 0.0
    thread.start()
    while not done.is_set():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
        np.sqrt(2.0)
    thread.join()
    shortest = min(seconds)
    assert longest < 0.5 * shortest, (
        f"main thread stalled {longest:.3f} s; the shortest of {len(seconds)} calls took {shortest:.3f} s"
    )
