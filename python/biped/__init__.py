"""The compliant 5-link biped of *Compliant Biped Walking on Uneven Terrain with Point Feet*
(Int. J. Advanced Robotic Systems, DOI 10.5772/62330) from Python.

Every function runs on the same Rust simulation core as the ``biped`` command line, the desktop
tuner and the browser, so a run here has the same trace hash as ``biped run`` with the same
preset, duration and ``--set`` overrides.

    >>> import biped
    >>> r = biped.run("paper", duration=5)
    >>> r.summary["msm_speed_mean_mps"], r.trace_hash
    >>> r.to_pandas().plot(x="time_s", y="hip_vx")

Bad input raises ``ValueError`` with the core's message (the one the CLI prints). The GIL is
released while the core computes; ``sweep``, ``push_recovery``, ``tune`` and ``score`` use every
core.
"""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _biped
from ._biped import Walk

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__version__: str = _biped.__version__
DEFAULT_BASE_URL: str = _biped.DEFAULT_BASE_URL

__all__ = [
    "DEFAULT_BASE_URL",
    "RunResult",
    "Walk",
    "dynamics",
    "export_mjcf",
    "link",
    "params",
    "presets",
    "push_recovery",
    "run",
    "score",
    "stability",
    "sweep",
    "trace_columns",
    "tune",
    "value",
]

#: ``KEY=VALUE`` strings (as ``--set`` takes them, events ``e=T:KEY=VALUE`` included) or a
#: mapping of keys to values.
Sets = Union[Sequence[str], Mapping[str, Any], None]


def _sets(sets: Sets) -> List[str]:
    """``--set`` strings from a sequence of them or from a mapping."""
    if sets is None:
        return []
    if isinstance(sets, str):
        return [sets]
    if isinstance(sets, Mapping):
        out = []
        for k, v in sets.items():
            if isinstance(v, bool):
                v = "true" if v else "false"
            elif isinstance(v, float):
                v = repr(v)  # shortest round-trip, as the core writes numbers
            out.append(f"{k}={v}")
        return out
    return [str(s) for s in sets]


def _column(kind: str, data: bytearray) -> np.ndarray:
    if kind == "f8":
        return np.frombuffer(data, dtype="<f8")
    if kind == "bool":
        return np.frombuffer(data, dtype=np.uint8).view(np.bool_)
    if kind == "side":
        return np.where(np.frombuffer(data, dtype=np.uint8) == 0, "right", "left")
    raise ValueError(f"unknown column kind {kind!r}")  # pragma: no cover


class RunResult:
    """One walk: ``summary`` (the JSON object ``biped run`` prints, as a dict), ``trace_hash``
    (16 hex digits), ``link`` (its share link) and ``trace`` (the columns of ``trace.csv`` as
    numpy arrays: numbers as float64, flags as bool, ``support`` as "right"/"left")."""

    def __init__(self, summary: Dict[str, Any], trace: Dict[str, np.ndarray]):
        self.summary: Dict[str, Any] = summary
        self.trace: Dict[str, np.ndarray] = trace

    @property
    def trace_hash(self) -> str:
        return self.summary["trace_hash"]

    @property
    def link(self) -> str:
        return self.summary["link"]

    @property
    def fell(self) -> bool:
        return bool(self.summary["fell"])

    def to_pandas(self) -> "pandas.DataFrame":
        """The trace as a pandas DataFrame, one row per control sample (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame(self.trace)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"RunResult(trace_hash={s['trace_hash']!r}, duration_s={s.get('duration_s')}, "
            f"fell={s['fell']}, rows={len(next(iter(self.trace.values()), []))})"
        )


def run(
    link_or_preset: str = "paper",
    duration: Optional[float] = None,
    sets: Sets = None,
    *,
    trace: bool = True,
    base_url: str = DEFAULT_BASE_URL,
) -> RunResult:
    """Walks a built-in preset or a share link (its events included) for ``duration`` seconds
    (default: the link's stop time, else 20) with ``sets`` applied, like ``biped run``.
    ``trace=False`` keeps only the summary. A comparison link (``a=…``) runs its main run."""
    text, columns = _biped.run(link_or_preset, duration, _sets(sets), trace, base_url)
    summary = json.loads(text)
    return RunResult(summary, {name: _column(kind, data) for name, kind, data in columns})


def sweep(
    spec: Union[Mapping[str, Any], str],
    sets: Sets = None,
    *,
    jobs: Optional[int] = None,
) -> Dict[str, Any]:
    """A robustness sweep (``biped sweep``), from its definition: ``{"preset": "paper",
    "axes": [{"key": "kv", "lo": 0.5, "hi": 2, "n": 4}], "seeds": 3, "duration": 10,
    "tolerance": 0.05, "ties": [{"key": "kt", "to": "kn"}]}`` (every field but ``axes``
    optional). Returns the CLI's summary (runs, cells, valid, successes, success_fraction,
    fingerprint, jobs, wall_s), the expanded ``definition`` and ``rows``: the lines of
    ``results.jsonl`` in run order (``pandas.DataFrame(result["rows"])`` tabulates them)."""
    text = spec if isinstance(spec, str) else json.dumps(spec)
    return json.loads(_biped.sweep(text, _sets(sets), jobs))


def push_recovery(
    link_or_preset: str = "paper",
    sets: Sets = None,
    *,
    jobs: Optional[int] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Push recovery (``biped push-recovery``): the largest forward and backward push
    survived at each phase of a settled step. ``options`` are the core's ``PushOptions``:
    phases, duration_s, tolerance_mps, settle_steps, walk_after_s, settled_window_s,
    resolution_ns. Returns the command's JSON as a dict."""
    return json.loads(
        _biped.push_recovery(link_or_preset, _sets(sets), json.dumps(options), jobs)
    )


def stability(
    link_or_preset: str = "flat",
    sets: Sets = None,
    *,
    settle_steps: Optional[int] = None,
    basin_steps: Optional[int] = None,
    basin_tol_mps: Optional[float] = None,
    spread_duration_s: Optional[float] = None,
) -> Dict[str, Any]:
    """Step-to-step stability at the middle support moment (``biped stability``): fixed
    point, Floquet multipliers, 2-step cycle, gait sensitivity norm, basin; on rough terrain
    the step-to-step spread. Returns the command's JSON as a dict."""
    return json.loads(
        _biped.stability(
            link_or_preset,
            _sets(sets),
            settle_steps,
            basin_steps,
            basin_tol_mps,
            spread_duration_s,
        )
    )


def tune(
    free: Union[str, Sequence[str]],
    objective: str,
    budget: int,
    link_or_preset: str = "paper",
    sets: Sets = None,
    *,
    seed: int = 0,
    sigma: Optional[float] = None,
    popsize: Optional[int] = None,
    duration: Optional[float] = None,
    jobs: Optional[int] = None,
) -> Dict[str, Any]:
    """Auto-tune (``biped tune``): CMA-ES over the ``free`` parameters (``"kv"`` or
    ``"kv:0.3:2"`` or ``"kv:0.05:1.5:log"``, a list or one comma-separated string) for the
    ``objective`` (``reach``, ``rough``, ``speed-range``, ``push``, ``efficiency`` or
    ``map=<map text>``), ``budget`` evaluations, from ``link_or_preset`` with ``sets``.
    Deterministic from ``seed``: the evaluations are the CLI's, bit for bit, for any ``jobs``.
    Returns the command's JSON (``start_score``, ``best_score``, ``heldout_start_score``,
    ``heldout_best_score``, ``evaluations``, ``best_link``, ``tune_link``, ``seconds`` …) with
    ``rows``: every evaluation as ``evaluations.jsonl`` has it."""
    keys = free if isinstance(free, str) else ",".join(free)
    parts = [f"free={keys}", f"budget={int(budget)}", f"seed={int(seed)}"]
    if sigma is not None:
        parts.append(f"sigma={float(sigma)!r}")
    if popsize is not None:
        parts.append(f"popsize={int(popsize)}")
    if duration is not None:
        parts.append(f"duration={float(duration)!r}")
    # The objective comes last: a map's text has ';' of its own.
    parts.append(f"objective={objective}")
    return json.loads(_biped.tune(";".join(parts), link_or_preset, _sets(sets), jobs))


def score(
    link_or_preset: str,
    objective: str,
    sets: Sets = None,
    *,
    duration: Optional[float] = None,
    jobs: Optional[int] = None,
) -> Dict[str, Any]:
    """An auto-tune objective's score of one preset (``biped score``): ``score``,
    ``heldout_score``, ``objective``, ``duration_s``, ``preset``, ``scenarios`` and
    ``heldout_scenarios`` (each walk's grade). Scoring a tune's ``best_link`` gives its
    ``best_score`` exactly."""
    return json.loads(_biped.score(link_or_preset, objective, _sets(sets), duration, jobs))


def params() -> List[Dict[str, Any]]:
    """The parameter registry: one dict per key with its group, symbol, unit, kind, range
    (min, max; choices for a choice), the ``paper`` preset's default (as links write it),
    whether it applies live or at a reset, the paper's equation and its meaning."""
    return json.loads(_biped.params())


def presets() -> List[str]:
    """Names of the built-in presets."""
    return list(_biped.presets())


def link(link_or_preset: str = "paper", sets: Sets = None, *, base_url: str = DEFAULT_BASE_URL) -> str:
    """The share link of a preset with ``sets`` applied (``biped link``)."""
    return _biped.link(link_or_preset, _sets(sets), base_url)


def value(link_or_preset: str, key: str, sets: Sets = None) -> str:
    """The value of parameter ``key`` in a preset or link, as links write it."""
    return _biped.value(link_or_preset, key, _sets(sets))


def trace_columns() -> List[Dict[str, str]]:
    """Name, unit and meaning of every column of ``trace.csv`` (and of ``RunResult.trace``)."""
    return [{"name": n, "unit": u, "meaning": m} for n, u, m in _biped.trace_columns()]


def dynamics(
    q: Sequence[float],
    qd: Optional[Sequence[float]] = None,
    link_or_preset: str = "paper",
    sets: Sets = None,
) -> Dict[str, Any]:
    """Eq. (1) at one state, as ``biped model`` prints it: ``M`` (7×7), ``bias``
    (C(q,q̇)q̇ + G(q)), ``gravity`` (G(q)), ``points`` (joints and feet, world, m), ``com``,
    the foot Jacobians ``J_st`` and ``J_sw`` (2×7) and ``energy``. ``q = [x_c, y_c, θst0,
    θst1, θst2, θsw2, θsw1]`` (m, rad), ``qd`` its rates (default zero); the body is the
    preset's (Table 1 for the built-in ones)."""
    qv = [float(x) for x in np.asarray(q, dtype=float).ravel()]
    qdv = None if qd is None else [float(x) for x in np.asarray(qd, dtype=float).ravel()]
    d = json.loads(_biped.dynamics(qv, qdv, link_or_preset, _sets(sets)))
    for k in ("M", "bias", "gravity", "com", "J_st", "J_sw"):
        d[k] = np.asarray(d[k], dtype=float)
    d["points"] = {k: np.asarray(v, dtype=float) for k, v in d["points"].items()}
    return d


def export_mjcf(
    path: Union[str, "os.PathLike[str]", None] = None,
    link_or_preset: str = "paper",
    sets: Sets = None,
) -> str:
    """The walker as MuJoCo XML (``biped model --mjcf``): the preset's body (Table 1 for the
    built-in presets), planar joints with MuJoCo's qpos equal to the paper's q, motors limited
    to ±τ_max. Written to ``path`` when given; the text is returned either way. MuJoCo's soft
    contact is not eq. (2), and the tree keeps its support leg at the root (no role exchange)."""
    text = _biped.export_mjcf(link_or_preset, _sets(sets))
    if path is not None:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    return text
