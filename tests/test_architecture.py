"""The house: imports run one way (reference ← problems ← grader ← kinegrade), with no cycles."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLOORS = {"reference": 0, "problems": 1, "grader": 2, "kinegrade": 3}


def _modules():
    for floor in FLOORS:
        for path in sorted((ROOT / floor).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            yield floor, ".".join(parts), path


def _imports(module, path):
    """Absolute dotted names this module imports from the four floors (relative imports resolved)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
                if target.startswith("kinegrade."):
                    target = target[len("kinegrade."):]
            names = [f"{target}.{a.name}" for a in node.names] if not node.module or node.level else [target]
            for t in names:
                yield t
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("kinegrade."):
                    yield a.name[len("kinegrade."):]


def _floor(name):
    first = name.split(".")[0]
    return FLOORS.get(first, FLOORS["kinegrade"] if first in ("render", "prairielearn", "notebooks", "documents", "moodle") else None)


def test_no_floor_imports_one_above_it():
    for floor, module, path in _modules():
        for target in _imports(module, path):
            t = _floor(target)
            if t is None:
                continue
            assert t <= FLOORS[floor], f"{path.relative_to(ROOT)} imports {target} from a floor above"


def test_the_import_graph_has_no_cycles():
    graph = {}
    known = {m for _, m, _ in _modules()}
    for _, module, path in _modules():
        deps = set()
        for target in _imports(module, path):
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != module:
                deps.add(target)
        graph[module] = deps
    state = {}

    def visit(m, trail):
        if state.get(m) == "done":
            return
        assert state.get(m) != "open", "import cycle: " + " → ".join(trail + [m])
        state[m] = "open"
        for d in sorted(graph.get(m, ())):
            if not d.startswith(m + "."):  # a package importing its own submodules is not a cycle
                visit(d, trail + [m])
        state[m] = "done"

    for m in sorted(graph):
        visit(m, [])


def test_the_reference_solver_writes_no_text():
    for path in (ROOT / "reference").rglob("*.py"):
        source = path.read_text(encoding="utf-8")
        assert "bmatrix" not in source and "latex" not in source.lower().replace("latex2mathml", ""), path
