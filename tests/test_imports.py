"""The import graph of the package: no circle (a lazy import inside a function counts
too), the command line on top (nothing imports tanspace.cli but tanspace.cli), and
the models below everything (tanspace.model imports nothing else of tanspace)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: package folders and the module names they import as
PACKAGES = {ROOT / "tanspace": "tanspace", ROOT / "model": "tanspace.model"}


def _modules() -> dict[str, Path]:
    out = {}
    for folder, name in PACKAGES.items():
        for path in folder.rglob("*.py"):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            mod = ".".join([name, *parts])
            if folder == ROOT / "tanspace" and parts[:1] == ["model"]:
                continue
            out[mod] = path
    return out


def _imports(mod: str, path: Path, known: set[str]) -> set[str]:
    pkg = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            names = [base] + [f"{base}.{a.name}" for a in node.names]
        for n in names:
            while n and n not in known:
                n = n.rpartition(".")[0]
            if n and n != mod:
                found.add(n)
    return found


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {m: _imports(m, p, known) for m, p in mods.items()}


def test_no_import_circle():
    graph = _graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for dep in sorted(graph[m]):
            # a package's own __init__ importing its submodules is how packages work
            if dep.startswith(m + "."):
                continue
            if state.get(dep) == 1:
                return [*stack[stack.index(dep) :], dep]
            if dep not in state:
                found = visit(dep)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            circle = visit(m)
            assert circle is None, "import circle: " + " -> ".join(circle)


def test_layers():
    graph = _graph()
    for mod, deps in graph.items():
        if not mod.startswith("tanspace.cli"):
            bad = sorted(d for d in deps if d.startswith("tanspace.cli"))
            assert not bad, f"{mod} imports the command line ({', '.join(bad)})"
        if mod.startswith("tanspace.model"):
            bad = sorted(d for d in deps if not d.startswith("tanspace.model"))
            assert not bad, f"{mod}: the models import nothing else of tanspace ({', '.join(bad)})"
        if mod.startswith("tanspace.mesh"):
            bad = sorted(d for d in deps if d.startswith("tanspace.render"))
            assert not bad, f"{mod}: the mesh scenes sit below the render harness ({', '.join(bad)})"
        if mod in ("tanspace.maps", "tanspace.bands"):
            bad = sorted(d for d in deps if d.startswith(("tanspace.render", "tanspace.mesh")))
            assert not bad, f"{mod}: the map codec and the scene contract sit below both ({', '.join(bad)})"


def test_every_package_is_in_the_wheel():
    """Every folder of Python modules under tanspace/ (and model/) is one of
    pyproject.toml's packages: a new subpackage left out would be missing from a wheel."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"tanspace.model"}
    for init in (ROOT / "tanspace").rglob("__init__.py"):
        found.add(".".join(["tanspace", *init.parent.relative_to(ROOT / "tanspace").parts]))
    for py in (ROOT / "tanspace").rglob("*.py"):
        if "__pycache__" not in py.parts:
            assert (py.parent / "__init__.py").exists(), f"{py.relative_to(ROOT)}: its folder has no __init__.py"
    assert found == listed, (
        f"packages in pyproject.toml: missing {sorted(found - listed)}, extra {sorted(listed - found)}"
    )


def test_the_graph_is_read():
    graph = _graph()
    assert "tanspace.render.run" in graph and "tanspace.model.f9" in graph["tanspace.render.run"]
