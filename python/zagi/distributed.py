"""Ray for ``zagi evaluate --ray``, ``zagi sweep`` and RLlib: connecting to a cluster, the
evaluation's work units and ``ZagiLanding-v0`` as an RLlib env.

Ray is imported only inside the functions that need it: ``import zagi`` and a local
``zagi evaluate`` never import it (``tests/test_layers.py`` checks).

Connecting (``connect``): ADDRESS is what ``ray.init(address=...)`` takes: None (or "") for
Ray's default (``RAY_ADDRESS``, else a cluster started on this machine with ``ray start``,
else a new local Ray), ``"local"`` for a new local Ray, ``"auto"`` for a running cluster,
``HOST:PORT`` (a head node's GCS port, 6379 by default) or ``ray://HOST:PORT`` (Ray Client,
10001 by default). A ``HOST:PORT`` address is first tried with a plain TCP connect of a few
seconds, so a wrong or unreachable address is a ValueError at once rather than Ray's own
retries (a minute or more). A process that already called ``ray.init`` keeps its Ray. Ray's
usage statistics (reported to its makers) are off unless ``RAY_USAGE_STATS_ENABLED`` is set.

Evaluation work units (``run_grid``): a grid's episodes are cut, per cell and policy, into
blocks of consecutive episodes; each (cell, policy, block) is one Ray task that carries the
cell's full env keyword arguments and the block's seeds and runs the local code path on them
(``zagi.policies.make_policy`` and ``zagi.rollout.run_episodes``), keeping the tracks of the
grid's first ``tracks`` episodes. Episode k is still reset with seed ``seeds[k]`` in an env
of the same arguments, and the envs of a native batch do not interact, so the blocks merged
in episode order are the episodes a local run flies: the same results.json, tables, CSV and
plots whatever the block size and the number of workers. The autopilots act env by env; the
PPO network acts on the whole batch, and a matrix product over fewer rows rounds
differently in the last bit (torch's CPU kernels do), so a PPO block pads its observations
to the local run's batch, at the rows its episodes have there (``_Padded``); workers of
another CPU kind than the local machine may still round PPO's products otherwise. The PPO model's
files travel through Ray's object store, so the workers need no copy of the model folder;
they need ``zagi`` installed, as every node of a Ray cluster needs the driver's packages.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import socket
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from zagi.policies import MODEL_FILE, NORMALIZE_FILE, Policy, make_policy
from zagi.rollout import Cell, Episodes, cell_kwargs, run_episodes

__all__ = [
    "CONNECT_TIMEOUT_S",
    "DEFAULT_BLOCK",
    "blocks",
    "check_address",
    "check_ray",
    "connect",
    "merge_episodes",
    "register_rllib_env",
    "run_grid",
]

#: Episodes per work unit of ``zagi evaluate --ray`` unless ``block`` says otherwise.
DEFAULT_BLOCK = 25
#: Seconds the TCP check of a ``HOST:PORT`` address waits for the head node.
CONNECT_TIMEOUT_S = 5.0
#: The RLlib env name that ``register_rllib_env`` registers by default: the Gymnasium id.
RLLIB_ENV = "ZagiLanding-v0"

_INSTALL = "Ray is not installed; install the ray extra: pip install 'zagi[ray]'"


# -- connecting -------------------------------------------------------------------------------
def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a ``HOST:PORT`` or ``ray://HOST:PORT`` address; None for the
    addresses Ray resolves itself (``auto``, ``local``); ValueError naming ``ray`` otherwise."""
    if address in ("auto", "local"):
        return None
    rest = address[len("ray://"):] if address.startswith("ray://") else address
    host, sep, port = rest.rpartition(":")
    host = host.strip("[]")  # [::1]:6379
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536 or "/" in rest:
        raise ValueError(f"ray: expected HOST:PORT, ray://HOST:PORT, auto or local (as ray.init takes an address), "
                         f"got {address!r}")
    return host, int(port)


def check_address(address: str | None, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """ValueError naming ``ray`` where ``address`` is malformed, or is a ``HOST:PORT`` that
    no server answers within ``timeout`` seconds; None and ``auto``/``local`` pass."""
    if not address:
        return
    target = _host_port(address)
    if target is None:
        return
    try:
        with socket.create_connection(target, timeout=timeout):
            pass
    except OSError as e:
        reason = "timed out" if isinstance(e, TimeoutError) else (e.strerror or str(e))
        raise ValueError(f"ray: cannot reach the Ray cluster at {address} ({reason} within {timeout:g} s); "
                         f"is its head node running (`ray start --head`) and the port open?") from e


def check_ray(address: str | None) -> None:
    """ValueError naming ``ray`` where Ray is not installed or ``address`` is bad
    (``check_address``); imports no Ray."""
    if importlib.util.find_spec("ray") is None:
        raise ValueError(f"ray: {_INSTALL}")
    check_address(address)


def connect(address: str | None, **init_kwargs: Any) -> bool:
    """Connects this process to Ray at ``address`` (see the module's doc); True where it
    called ``ray.init`` (the caller then calls ``ray.shutdown``), False where the process
    already had Ray. ValueError naming ``ray`` for a bad or unreachable address, or no Ray."""
    try:
        import ray
    except ImportError as e:
        raise ValueError(f"ray: {_INSTALL}") from e
    if ray.is_initialized():
        return False
    check_address(address)
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": "WARNING", **init_kwargs}
    try:
        ray.init(address=address or None, **kwargs)
    except (ConnectionError, RuntimeError) as e:  # no cluster there, or another Ray version
        raise ValueError(f"ray: cannot connect to the Ray cluster at {address!r}: {e}") from e
    return True


def _disconnect(started: bool) -> None:
    if started:
        import ray

        ray.shutdown()


# -- evaluation work units --------------------------------------------------------------------
def blocks(n: int, size: int) -> list[tuple[int, int]]:
    """The (start, stop) episode ranges of ``n`` episodes cut into blocks of ``size``."""
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise ValueError(f"block: expected a positive integer (episodes per work unit), got {size!r}")
    return [(lo, min(lo + size, n)) for lo in range(0, n, size)]


def merge_episodes(parts: Sequence[Episodes]) -> Episodes:
    """The episodes of consecutive blocks as one :class:`Episodes`, in block order."""
    if len(parts) == 1:
        return parts[0]
    return Episodes(
        seeds=[s for p in parts for s in p.seeds],
        end={name: np.concatenate([p.end[name] for p in parts]) for name in parts[0].end},
        start=np.concatenate([p.start for p in parts]),
        returns=np.concatenate([p.returns for p in parts]),
        steps=np.concatenate([p.steps for p in parts]),
        effort=np.concatenate([p.effort for p in parts]),
        variation=np.concatenate([p.variation for p in parts]),
        tracks=[t for p in parts for t in p.tracks],
    )


def _model_files(path: Path) -> dict[str, bytes]:
    """The model folder's files that ``load_learned`` reads, as bytes."""
    return {name: (path / name).read_bytes() for name in (MODEL_FILE, NORMALIZE_FILE, "config.toml") if (path / name).is_file()}


# The model folders a worker process has written, by the digest of their files.
_FOLDERS: dict[str, Path] = {}


def _worker_policy(name: str, files: dict[str, bytes], env_kwargs: dict[str, Any]) -> Policy:
    """The learned policy ``name`` of the model files, for the task of ``env_kwargs``; the
    files are written once per worker, the network loaded once (``load_learned``)."""
    digest = hashlib.sha256(b"".join(hashlib.sha256(files[k]).digest() for k in sorted(files))).hexdigest()
    if digest not in _FOLDERS:
        folder = Path(tempfile.mkdtemp(prefix="zagi-ppo-"))
        for file, data in files.items():
            (folder / file).write_bytes(data)
        _FOLDERS[digest] = folder
    return make_policy(name, env_kwargs, _FOLDERS[digest])


class _Padded:
    """A batch policy that acts on the rows ``offset ... offset + m`` of a batch of
    ``total`` observations (the others zero), as it would on the whole grid's batch."""

    def __init__(self, policy: Policy, offset: int, total: int) -> None:
        self.policy, self.offset, self.total = policy, offset, total

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        rows = slice(self.offset, self.offset + len(obs))
        full = np.zeros((self.total, *obs.shape[1:]), dtype=obs.dtype)
        full[rows] = obs
        starts = None
        if episode_start is not None:
            starts = np.zeros(self.total, dtype=np.bool_)
            starts[rows] = episode_start
        actions, state = self.policy.predict(full, state=state, episode_start=starts, deterministic=deterministic)
        return actions[rows], state


def _run_block(name: str, env_kwargs: dict[str, Any], seeds: list[int], tracks: int,
               model_files: dict[str, bytes] | None, offset: int = 0, total: int = 0) -> Episodes:
    """One work unit: policy ``name`` on the env of ``env_kwargs`` for the block's seeds,
    through the local path (``make_policy``, ``run_episodes``); the block's episodes are
    ``offset ...`` of the grid's ``total`` (PPO acts on a batch of that size)."""
    policy: Policy
    if model_files is not None:
        policy = _Padded(_worker_policy(name, model_files, env_kwargs), offset, max(total, offset + len(seeds)))
    else:
        policy = make_policy(name, env_kwargs)
    return run_episodes(policy, seeds, env_kwargs, tracks=tracks)


def run_grid(policies: list[str], cells: list[Cell], seeds: list[int], folders: dict[str, Path], tracks: int, progress: bool,
             address: str | None, block: int = DEFAULT_BLOCK,
             plant: dict[str, Any] | None = None) -> dict[str, dict[Cell, Episodes]]:
    """``zagi.evaluate``'s grid on Ray: every policy's episodes in every cell, as the local
    ``_run_grid`` returns them, from one Ray task per (cell, policy, block); ``plant``: the
    plant keywords of every cell's env."""
    from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]

    ranges = blocks(len(seeds), block)
    started = connect(address)
    try:
        import ray

        task = ray.remote(num_cpus=1)(_run_block)
        # The learned policies' model files travel once, through the object store.
        files = {name: ray.put(_model_files(folder)) for name, folder in folders.items() if name in policies}
        pending: dict[Any, tuple[str, Cell, int]] = {}
        for cell in cells:
            kwargs = cell_kwargs(cell, plant)
            for name in policies:
                for b, (lo, hi) in enumerate(ranges):
                    ref = task.remote(name, kwargs, seeds[lo:hi], max(0, min(tracks - lo, hi - lo)),
                                      files.get(name), lo, len(seeds))
                    pending[ref] = (name, cell, b)
        done: dict[tuple[str, Cell, int], Episodes] = {}
        with tqdm(total=len(pending), unit="block", desc="evaluate (ray)", disable=not progress) as bar:
            waiting = list(pending)
            while waiting:
                ready, waiting = ray.wait(waiting, num_returns=1)
                for ref in ready:
                    done[pending[ref]] = ray.get(ref)
                    bar.update(1)
    finally:
        _disconnect(started)
    # The local path's order: per policy, the cells in grid order.
    results: dict[str, dict[Cell, Episodes]] = {p: {} for p in policies}
    for cell in cells:
        for name in policies:
            results[name][cell] = merge_episodes([done[(name, cell, b)] for b in range(len(ranges))])
    return results


# -- RLlib ------------------------------------------------------------------------------------
def _make_rllib_env(env_config: Any) -> Any:
    """RLlib's env creator: ``ZagiLanding-v0`` with the env config as its keyword arguments
    (importing ``zagi`` in the env runner registers the Gymnasium id)."""
    import gymnasium as gym

    import zagi  # noqa: F401

    return gym.make("ZagiLanding-v0", **dict(env_config or {}))


def register_rllib_env(name: str = RLLIB_ENV) -> str:
    """Registers ``ZagiLanding-v0`` with Ray Tune's registry under ``name`` (by default
    its Gymnasium id), so that RLlib's env runners, on any node, build it by name:
    ``PPOConfig().environment(name, env_config={...})`` with ``env_config`` its keyword
    arguments. Returns ``name``."""
    try:
        from ray.tune.registry import register_env
    except ImportError as e:
        raise ValueError(f"ray: {_INSTALL}") from e
    register_env(name, _make_rllib_env)
    return name
