"""The package's module layers: imports between python/zagi modules point one way (no
circle), lower layers never import higher ones, the lower layers import without torch, and
nothing but ``--ray``, ``zagi sweep`` and RLlib imports Ray."""

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "zagi"

# Each module may import only modules of lower layers (and of its own layer where listed
# together below, as long as there is no circle): the spec in the core, then the env's
# renderer, the env, the native batch, its stable-baselines3 adapter (imported lazily by
# the vector env), the vector env and the policies, the figures and rollouts, the plots,
# the commands (training beside its config's schema) and the command line (beside it the
# README's headline table and ``make results``'s steps, which import only the standard
# library).
LAYERS = [
    {"render", "pages"},
    {"env", "metrics"},
    {"batch"},
    {"sb3"},
    {"vector", "policies"},
    {"__init__", "rollout", "residual"},
    {"plots", "distributed"},
    {"simulate", "evaluate", "ablation", "train", "train_config", "demo", "envelope", "anatomy", "lq_bound"},
    {"sweep_cells", "airframe_report"},
    {"sweep"},
    {"cli", "headline", "results"},
]


def package_imports() -> dict[str, set[str]]:
    """Module -> the package modules it imports (anywhere in the file, lazily too); the
    native ``zagi._core`` is below them all and not counted."""
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    graph: dict[str, set[str]] = {}
    for module in modules:
        tree = ast.parse((PACKAGE / f"{module}.py").read_text(), filename=f"{module}.py")
        deps: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    parts = alias.name.split(".")
                    if parts[0] == "zagi":
                        deps.add(parts[1] if len(parts) > 1 else "__init__")
            elif isinstance(node, ast.ImportFrom):
                parts = (node.module or "").split(".")
                if node.level == 0 and parts[0] != "zagi":
                    continue
                sub = parts[1] if node.level == 0 and len(parts) > 1 else (parts[0] if node.level and parts[0] else None)
                if sub is not None:
                    deps.add(sub)
                else:  # from zagi import x: a module, the native core, or a name of the package
                    named = {alias.name for alias in node.names}
                    deps |= named & modules
                    if named - modules - {"_core"}:
                        deps.add("__init__")
        graph[module] = {d for d in deps if d in modules and d != module}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every import circle, as a path that returns to its start (depth-first search)."""
    found, state = [], {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = "open"
        for dep in sorted(graph[node]):
            if state.get(dep) == "open":
                found.append(path[path.index(dep):] + [dep])
            elif dep not in state:
                visit(dep, path + [dep])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return found


def test_the_parser_sees_the_known_imports():
    graph = package_imports()
    assert {"env", "metrics", "policies"} <= graph["rollout"]
    assert "policies" in graph["__init__"] and "__init__" in graph["cli"]
    # A circle is found where there is one.
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]


def test_the_module_graph_has_no_circle():
    assert cycles(package_imports()) == []


def test_every_module_imports_only_lower_layers():
    graph = package_imports()
    rank = {m: i for i, layer in enumerate(LAYERS) for m in layer}
    assert set(graph) == set(rank), "a module of python/zagi is missing from LAYERS"
    upward = [(m, d) for m, deps in graph.items() for d in deps if rank[d] > rank[m]]
    assert upward == []


def test_policies_rollout_and_evaluate_import_without_torch():
    # stable-baselines3 and torch are imported only where a PPO model is loaded or trained.
    code = ("import sys; sys.modules['torch'] = None; sys.modules['stable_baselines3'] = None; "
            "import zagi.vector, zagi.policies, zagi.rollout, zagi.metrics, zagi.plots, zagi.evaluate, zagi.train_config, "
            "zagi.train, zagi.cli")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_no_module_imports_ray_and_a_local_evaluation_runs_without_it(tmp_path):
    # Ray is imported only inside the functions that use it (zagi.distributed, zagi.sweep).
    code = ("import sys; import zagi, zagi.env, zagi.vector, zagi.policies, zagi.rollout, zagi.metrics, zagi.plots, "
            "zagi.evaluate, zagi.train, zagi.simulate, zagi.demo, zagi.distributed, zagi.sweep, zagi.cli; "
            "loaded = sorted(m for m in sys.modules if m == 'ray' or m.startswith('ray.')); "
            "assert not loaded, loaded")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    # Without Ray installed: zagi evaluate runs, and --ray is one line naming it and the extra.
    code = ("import sys; sys.modules['ray'] = None; from zagi import cli; "
            f"args = ['evaluate', '--policies', 'pid', '--episodes', '1', '--turbulence', 'none', '--crosswind', '0', "
            f"'--trajectories', '1', '--no-progress', '--out', {str(tmp_path / 'local')!r}]; "
            "assert cli.main(args) == 0; "
            f"sys.exit(cli.main([*args[:-1], {str(tmp_path / 'ray')!r}, '--ray']))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 2, out.stderr
    last = out.stderr.strip().splitlines()[-1]
    assert last.startswith("zagi evaluate: error: ray:") and "zagi[ray]" in last, out.stderr
    assert (tmp_path / "local" / "results.json").is_file() and not (tmp_path / "ray").exists()
