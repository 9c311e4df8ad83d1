"""The hand-written type stubs (python/manipcd.pyi, installed beside the module) against the
module itself: the same public names, the same members of every class, the same parameter names
and default methods of every function, so that the stubs cannot fall behind the bindings."""
import ast
import re
from pathlib import Path

import pytest

import manipcd

STUB = Path(manipcd.__file__).with_name("manipcd.pyi")
SOURCE_STUB = Path(__file__).resolve().parents[2] / "python" / "manipcd.pyi"


def stub_tree():
    assert STUB.exists(), f"no stubs beside the module: {STUB}"
    assert STUB.read_text() == SOURCE_STUB.read_text(), "build tree stubs differ from python/"
    return ast.parse(STUB.read_text())


def names_in(body):
    out = {}
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            out[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[node.target.id] = node
    return out


def public(name):
    return not name.startswith("__")


def module_members(obj):
    base = set(dir(object)) | {"__module__", "__doc__", "__init__", "__bool__", "__repr__"}
    return {n for n in dir(obj) if n not in base and public(n) and not n.startswith("_pybind11")}


def signature_params(fn):
    """Parameter names of a pybind11 function, from the first line of its docstring."""
    first = fn.__doc__.splitlines()[0]
    inside = first[first.index("(") + 1:first.rindex(") ->")]
    return [m for m in re.findall(r"(?:^|, )(\*|\w+)(?=: |\s*$|,)", inside) if m != "self"]


def stub_params(node):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args if x.arg != "self"]
    if a.kwonlyargs:
        names += ["*"] + [x.arg for x in a.kwonlyargs]
    return names


def test_module_names_equal_the_stub_names():
    stub = names_in(stub_tree().body)
    module = {n for n in dir(manipcd) if public(n) and not n.startswith("_pybind11")}
    module -= {"__version__"}
    assert sorted(module - set(stub)) == [], "in the module, missing from the stubs"
    assert sorted(set(stub) - module - {"__version__"}) == [], "in the stubs, not in the module"


def test_class_members_equal_the_stub_members():
    stub = names_in(stub_tree().body)
    for name, node in stub.items():
        if not isinstance(node, ast.ClassDef) or name == "Error":
            continue
        in_stub = {n for n in names_in(node.body) if public(n)}
        in_module = module_members(getattr(manipcd, name))
        assert in_module == in_stub, f"{name}: module only {in_module - in_stub}, stub only {in_stub - in_module}"


def functions():
    stub = names_in(stub_tree().body)
    for name, node in stub.items():
        if isinstance(node, ast.FunctionDef):
            yield name, getattr(manipcd, name), node
        elif isinstance(node, ast.ClassDef) and name != "Error":
            for m, sub in names_in(node.body).items():
                if isinstance(sub, ast.FunctionDef) and public(m) and not sub.decorator_list:
                    yield f"{name}.{m}", getattr(getattr(manipcd, name), m), sub


@pytest.mark.parametrize("name,fn,node", list(functions()), ids=[f[0] for f in functions()])
def test_parameter_names_equal_the_stub(name, fn, node):
    assert signature_params(fn) == stub_params(node), name


def test_method_defaults_are_left_to_the_module():
    # Every `method=` default is the C++ Request's, which the stubs must not restate.
    for name, _, node in functions():
        a = node.args
        for arg, default in zip(a.kwonlyargs + a.args[len(a.args) - len(a.defaults):],
                                a.kw_defaults + a.defaults):
            if arg.arg == "method":
                assert isinstance(default, ast.Constant) and default.value is Ellipsis, name
    assert manipcd.DEFAULT_METHOD in manipcd.METHODS
