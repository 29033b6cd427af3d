"""The house: imports run one way (reference ← problems ← grader ← kinegrade), with no cycles; products are rooms
that do not reach into each other; the installed package is exactly the source tree."""

import ast
import tomllib
from pathlib import Path

from kinegrade._layout import FLOORS as CHECKOUT_FLOORS

ROOT = Path(__file__).resolve().parents[1]
FLOORS = {"reference": 0, "problems": 1, "grader": 2, "kinegrade": 3}
#: The one rendering layer every product may use (it imports no product).
SHARED_PRODUCT = "render"


def _product_folders() -> list:
    """Every product: each package folder of kinegrade/ (a new one is covered by being made)."""
    return sorted(p.name for p in (ROOT / "kinegrade").iterdir() if (p / "__init__.py").is_file())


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
            names = [f"{target}.{a.name}".lstrip(".") for a in node.names] if not node.module or node.level else [target]
            for t in names:
                yield _installed(t)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("kinegrade."):
                    yield a.name[len("kinegrade."):]


def _installed(name):
    """A name as the checkout names it: ``kinegrade.problems.x`` (a product's relative import) is ``problems.x``."""
    parts = name.split(".")
    return ".".join(parts[1:]) if len(parts) > 1 and parts[0] == "kinegrade" and parts[1] in FLOORS else name


def _floor(name):
    """A dotted name's floor: a floor folder's, or the products' floor for anything of kinegrade/ (None: not ours)."""
    first = name.split(".")[0]
    if first in FLOORS:
        return FLOORS[first]
    if (ROOT / "kinegrade" / first).is_dir() or (ROOT / "kinegrade" / f"{first}.py").is_file():
        return FLOORS["kinegrade"]
    return None


def test_no_floor_imports_one_above_it():
    checked = 0
    for floor, module, path in _modules():
        for target in _imports(module, path):
            t = _floor(target)
            if t is None:
                continue
            checked += 1
            assert t <= FLOORS[floor], f"{path.relative_to(ROOT)} imports {target} from a floor above"
    assert checked > 300


def test_every_product_folder_is_on_the_products_floor():
    products = _product_folders()
    assert {"render", "prairielearn", "notebooks", "documents", "moodle"} <= set(products)
    assert all(_floor(f"{p}.x") == FLOORS["kinegrade"] for p in products)


def test_products_do_not_reach_into_each_other():
    """A product folder imports the floors below, kinegrade's own modules (files, templating, arguments, ...) and
    the rendering layer; never another product, and the rendering layer imports no product."""
    products = set(_product_folders())

    def product(name):
        parts = name.split(".")
        return parts[1] if len(parts) > 1 and parts[0] == "kinegrade" and parts[1] in products else None

    checked = 0
    for _, module, path in _modules():
        own = product(module)
        if own is None:
            continue
        for target in _imports(module, path):
            other = product(target)
            checked += other is not None
            if other is not None and other != own:
                assert other == SHARED_PRODUCT and own != SHARED_PRODUCT, \
                    f"{path.relative_to(ROOT)} imports {target}: products are rooms of their own"
    assert checked > 50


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


def test_the_installed_package_is_the_source_tree():
    """pyproject's package-dir maps the checkout's floors (named once, in kinegrade/_layout.py), and its packages
    list every package folder: a new subpackage missing there would be absent from a plain install."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert config["package-dir"] == {"kinegrade": "kinegrade", **{f"kinegrade.{f}": f for f in CHECKOUT_FLOORS}}
    found = set()
    for top in ("kinegrade", *CHECKOUT_FLOORS):
        for init in (ROOT / top).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / top).parts
            found.add(".".join(("kinegrade",) + ((top,) if top != "kinegrade" else ()) + rel))
    assert set(config["packages"]) == found, sorted(found ^ set(config["packages"]))


def test_no_module_is_a_crowded_room():
    """Outside the reference solver, a module of more than 400 lines does several jobs."""
    for floor in FLOORS:
        if floor == "reference":
            continue
        for path in (ROOT / floor).rglob("*.py"):
            n = len(path.read_text(encoding="utf-8").splitlines())
            assert n <= 400, f"{path.relative_to(ROOT)} has {n} lines"


def test_the_reference_solver_writes_no_text():
    for path in (ROOT / "reference").rglob("*.py"):
        source = path.read_text(encoding="utf-8")
        assert "bmatrix" not in source and "latex" not in source.lower().replace("latex2mathml", ""), path
