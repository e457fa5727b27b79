"""The package's layers import only from the layers before them (DESIGN.md §2)."""

import ast
import pathlib

import compas_curvefold

PACKAGE = pathlib.Path(compas_curvefold.__file__).parent

# Layers in order; a module may import from its own layer and the ones before it.  The .3dm reader
# and the RhinoCommon/rhino3dm conversion layer it uses import only geometry, and come before the
# pipeline, which reads models with them; every other io module writes results, after the pipeline.
LAYERS = [
    (
        "compas_curvefold.errors",
        "compas_curvefold._types",
        "compas_curvefold._json",
        "compas_curvefold._lazy",
        "compas_curvefold._settings",
    ),
    ("compas_curvefold.geometry",),
    ("compas_curvefold.mesh",),
    ("compas_curvefold.metrics",),
    ("compas_curvefold.kangaroo",),
    ("compas_curvefold.exact",),
    ("compas_curvefold.io.rhino.convert", "compas_curvefold.io.rhino.read"),
    ("compas_curvefold.pipeline",),
    ("compas_curvefold.io",),
    ("compas_curvefold.grasshopper",),
    ("compas_curvefold.cli",),
]


def layer_of(module):
    """Index of the layer a dotted module name belongs to (its longest matching prefix)."""
    best, length = None, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > length:
                best, length = index, len(prefix)
    return best


def imports_of(path):
    """Dotted names of the compas_curvefold modules a file imports (at any depth), with line numbers."""
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("compas_curvefold"):
            if node.module == "compas_curvefold":
                found += [(f"compas_curvefold.{alias.name}", node.lineno) for alias in node.names]
            else:
                found.append((node.module, node.lineno))
        elif isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names if alias.name.startswith("compas_curvefold")]
    return found


def package_modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        if name != "compas_curvefold":  # the lazy public API imports from every layer by design
            yield name, path


def test_every_module_belongs_to_a_layer():
    assert [name for name, _ in package_modules() if layer_of(name) is None] == []


def test_no_module_imports_from_a_later_layer():
    upward = []
    for name, path in package_modules():
        own = layer_of(name)
        for target, line in imports_of(path):
            if target == "compas_curvefold.__version__":
                continue
            other = layer_of(target)
            if other is None or other > own:
                upward.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {target}")
    assert upward == []


def test_the_checker_sees_an_upward_import(tmp_path):
    sample = tmp_path / "sample.py"
    sample.write_text("def f():\n    from compas_curvefold.pipeline.fold import fold\n")
    assert imports_of(sample) == [("compas_curvefold.pipeline.fold", 2)]
    assert layer_of("compas_curvefold.pipeline.fold") > layer_of("compas_curvefold.metrics.measures")
