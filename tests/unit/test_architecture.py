"""The import structure of the package: layers that import only downwards, no circles.

The intended layers, from the top (see docs/architecture.md). A module may import
modules of its own layer or of the layers below it, never above; imports inside the
package may not form a circle. Imports done lazily inside functions count too (they
are edges all the same); modules loaded by name through the study registry do not.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "beamparticle"

#: (layer name, module prefixes), top first; the longest matching prefix places a module
LAYERS = (
    ("commands", ("beamparticle.cli", "beamparticle.commands")),
    ("api", ("beamparticle.api", "beamparticle")),
    ("terminal", ("beamparticle.terminal",)),
    ("campaigns", ("beamparticle.campaigns",)),
    ("studies", ("beamparticle.studies",)),
    ("study files", ("beamparticle.study", "beamparticle.config")),
    (
        "models",
        (
            "beamparticle.lattice",
            "beamparticle.continuum",
            "beamparticle.drying",
            "beamparticle.imaging",
        ),
    ),
    ("coupling", ("beamparticle.coupling",)),
    ("geometry", ("beamparticle.geometry",)),
    ("io", ("beamparticle.io",)),
    (
        "foundations",
        (
            "beamparticle.sections",
            "beamparticle.errors",
            "beamparticle.progress",
            "beamparticle.stopping",
            "beamparticle.info",
            "beamparticle.version",
        ),
    ),
)


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> int:
    best, depth = None, -1
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > depth:
                best, depth = index, len(prefix)
    if best is None:
        raise AssertionError(f"{module} is in no layer: add it to LAYERS")
    return best


def imports_of(path: Path, modules) -> set[str]:
    """The package modules that `path` imports.

    ``from a import b`` is an edge to the module ``a.b`` when there is one (a submodule
    taken from its package), else to ``a`` (a name taken from a module).
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                found.add(submodule if submodule in modules else node.module)
    return {name for name in found if name in modules}


def import_graph() -> dict[str, set[str]]:
    modules = {module_name(path): path for path in PACKAGE.rglob("*.py")}
    return {
        name: {target for target in imports_of(path, modules) if target != name}
        for name, path in modules.items()
    }


def upward_edges(graph, module: str) -> list[str]:
    """The imports of `module` that run up to a higher layer."""
    return [
        f"{module} ({LAYERS[layer_of(module)][0]}) imports {target} "
        f"({LAYERS[layer_of(target)][0]})"
        for target in sorted(graph[module])
        if layer_of(target) < layer_of(module)
    ]


def find_circle(graph) -> list[str] | None:
    """A circle of imports in `graph` (depth-first search for a back edge), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(module: str):
        state[module] = 1
        stack.append(module)
        for target in sorted(graph[module]):
            if state.get(target) == 1:
                return stack[stack.index(target) :] + [target]
            if target not in state:
                circle = visit(target)
                if circle:
                    return circle
        stack.pop()
        state[module] = 2
        return None

    for module in sorted(graph):
        if module not in state:
            circle = visit(module)
            if circle:
                return circle
    return None


GRAPH = import_graph()


def test_every_module_has_a_layer():
    for module in GRAPH:
        layer_of(module)


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_run_downwards(module):
    upward = upward_edges(GRAPH, module)
    assert not upward, "\n".join(upward)


def test_no_import_circles():
    circle = find_circle(GRAPH)
    assert circle is None, "import circle: " + " -> ".join(circle or [])


#: what the failure laws (lattice/laws/) may import of the lattice: each other, the
#: criterion and the beam's kinematics; never the event loop that drives them, its
#: springs or its systems (a law is plugged into the solver, not built on it)
LAW_IMPORTS = (
    "beamparticle.lattice.laws",
    "beamparticle.lattice.failure",
    "beamparticle.lattice.beam",
)


def lattice_imports_beyond(graph, package: str, allowed) -> list[str]:
    """The imports of lattice modules by the modules of `package` outside `allowed`."""
    return [
        f"{module} imports {target}"
        for module in sorted(graph)
        if module == package or module.startswith(package + ".")
        for target in sorted(graph[module])
        if target.startswith("beamparticle.lattice")
        and not any(target == a or target.startswith(a + ".") for a in allowed)
    ]


def test_failure_laws_sit_below_the_solver():
    laws = [m for m in GRAPH if m.startswith("beamparticle.lattice.laws.")]
    assert {"beamparticle.lattice.laws.brittle", "beamparticle.lattice.laws.sawtooth"} <= set(laws)
    beyond = lattice_imports_beyond(GRAPH, "beamparticle.lattice.laws", LAW_IMPORTS)
    assert not beyond, "\n".join(beyond)


def test_the_checks_can_fail():
    assert lattice_imports_beyond(
        {"beamparticle.lattice.laws.new": {"beamparticle.lattice.fracture"}},
        "beamparticle.lattice.laws",
        LAW_IMPORTS,
    ) == ["beamparticle.lattice.laws.new imports beamparticle.lattice.fracture"]
    planted = {
        "beamparticle.lattice.model": {"beamparticle.config"},
        "beamparticle.config": {"beamparticle.geometry.specimen"},
        "beamparticle.geometry.specimen": {"beamparticle.config"},
    }
    assert upward_edges(planted, "beamparticle.lattice.model")
    assert find_circle(planted) == [
        "beamparticle.config",
        "beamparticle.geometry.specimen",
        "beamparticle.config",
    ]
    with pytest.raises(AssertionError, match="no layer"):
        layer_of("numpy")
