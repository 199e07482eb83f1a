"""The type stubs of the native module describe what it really exports."""

import ast
import inspect
from pathlib import Path

import cpgmotion
from cpgmotion import _native

STUB = Path(cpgmotion.__file__).with_name("_native.pyi")


def stub_names() -> dict[str, set[str]]:
    """Top-level names of the stub, and for each class the names of its members."""
    tree = ast.parse(STUB.read_text())
    names: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {
                item.name for item in node.body if isinstance(item, ast.FunctionDef) and item.name != "__init__"
            }
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = set()
    names.pop("FloatArray", None)
    return names


def test_every_stubbed_name_exists_in_the_module():
    for name, members in stub_names().items():
        assert hasattr(_native, name), name
        for member in members:
            assert hasattr(getattr(_native, name), member), f"{name}.{member}"


def test_every_public_name_of_the_module_is_stubbed():
    stubbed = stub_names()
    public = {name for name in dir(_native) if not name.startswith("_")}
    assert public <= set(stubbed), public - set(stubbed)
    for name in stubbed:
        value = getattr(_native, name)
        if inspect.isclass(value) and not issubclass(value, Exception):
            members = {m for m in vars(value) if not m.startswith("_")}
            assert members <= stubbed[name], (name, members - stubbed[name])
