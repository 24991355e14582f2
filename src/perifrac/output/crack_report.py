"""``perifrac crack RUN_DIR``: each crack of a run's last frame, its length, tips and
directions, with the method's sensitivity to its threshold and fitting radius.

The cracks are read (:func:`perifrac.output.crack_path.extract`) from the damage of the
run's last VTK frame (``series.pvd``'s last data set, a ``.vtu`` or a parallel run's
``.pvtu`` and its pieces), at :data:`~perifrac.output.crack_path.CRACK_DAMAGE`, each from
``--from`` or else from the case's pre-crack end nearest it. A crack that starts within a
horizon of a pre-crack's end has its kink angle too: its directions less the pre-crack's own
direction out of that end (the secant's, and the median of the sensitivity table's local
directions, whose spread is the table's). For each crack the same quantities
are read again at the thresholds :data:`~perifrac.output.crack_path.THRESHOLDS` (the crack
there is the one sharing most of its particles), and its local direction at each distance
``--at`` for fitting radii of :data:`~perifrac.output.crack_path.RADII` horizons, so that the
spread of the answer shows. A run without frames (``output.vtk: false``) is read from its
``crack_path.csv``: lengths, tips and secant directions, no sensitivity.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from perifrac.errors import CaseError
from perifrac.output import crack_path, style

#: the default distances along a crack at which its direction is given, in horizons: the
#: kink just past the start (one horizon, the nearest a direction is resolved), and two
#: farther out
AT_HORIZONS = (1.0, 2.0, 4.0)


def parse_numbers(text: str | None, key: str) -> list[float] | None:
    """``"1,2.5"`` as [1.0, 2.5]; None for None; a :class:`CaseError` naming ``key`` for
    anything else."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or not all(math.isfinite(v) for v in values):
        raise CaseError(key, text, "must be finite numbers in metres, comma-separated")
    return values


def _not_a_run(run_dir: Path, why: str) -> CaseError:
    return CaseError(
        "RUN_DIR",
        str(run_dir),
        f"{why}; give the directory of a `perifrac run` (its series.pvd and vtk/ frames, or "
        "its crack_path.csv)",
    )


def _frame_files(run_dir: Path) -> tuple[list[Path], float] | None:
    """The files of the last frame in ``series.pvd`` (its ``.vtu``, or a ``.pvtu``'s pieces)
    and its time; None without frames."""
    pvd = run_dir / "series.pvd"
    if not pvd.is_file():
        return None
    try:
        sets = list(ET.parse(pvd).getroot().iter("DataSet"))
    except (ET.ParseError, OSError) as exc:
        raise _not_a_run(run_dir, f"has an unreadable series.pvd ({exc})") from None
    if not sets:
        return None
    last = run_dir / sets[-1].get("file", "")
    time = float(sets[-1].get("timestep", "nan"))
    if last.suffix == ".pvtu" and last.is_file():
        pieces = [
            last.parent / p.get("Source", "") for p in ET.parse(last).getroot().iter("Piece")
        ]
        return pieces, time
    return [last], time


def read_run(run_dir: Path) -> dict:
    """What a run directory tells of its cracks: ``points`` (n, d) m and ``damage`` (n,) of
    its last frame (or None), ``cracks`` of its crack_path.csv where there is no frame,
    ``spacing`` and ``horizon`` (m, summary.json), ``starts`` (the pre-cracks' end points,
    (k, d) m, or None), ``dim``, ``source`` (what was read) and ``time`` (s)."""
    import meshio

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise _not_a_run(run_dir, "is not a directory")
    try:
        summary = json.loads((run_dir / "summary.json").read_text())
        spacing, horizon = float(summary["dx"]), float(summary["horizon"])
        dim = 3 if summary.get("dimension") == "3d" else 2
    except (OSError, ValueError, KeyError, TypeError):
        raise _not_a_run(run_dir, "holds no readable summary.json") from None
    starts, ends = _starts(run_dir, dim)
    out = {"spacing": spacing, "horizon": horizon, "dim": dim, "starts": starts, "ends": ends}
    frame = _frame_files(run_dir)
    if frame is not None:
        files, time = frame
        try:
            meshes = [meshio.read(f) for f in files]
            points = np.vstack([m.points[:, :dim] for m in meshes])
            damage = np.concatenate([np.asarray(m.point_data["damage"]) for m in meshes])
        except (OSError, KeyError, ValueError) as exc:
            raise _not_a_run(run_dir, f"has an unreadable last frame ({exc})") from None
        names = ", ".join(f.relative_to(run_dir).as_posix() for f in files[:1])
        return out | {"points": points, "damage": damage, "cracks": None, "time": time,
                      "source": f"last frame ({names}, t = {time:g} s)"}  # fmt: skip
    csv = run_dir / crack_path.CSV_NAME
    if csv.is_file():
        try:
            cracks = crack_path.read_csv(csv)
        except (OSError, KeyError, ValueError) as exc:
            raise _not_a_run(run_dir, f"has an unreadable {csv.name} ({exc})") from None
        return out | {"points": None, "damage": None, "cracks": cracks, "time": None,
                      "source": f"{csv.name} (no frames: no sensitivity)"}  # fmt: skip
    raise _not_a_run(run_dir, "holds no frames (series.pvd) and no crack_path.csv")


def _starts(run_dir: Path, dim: int) -> tuple[np.ndarray | None, list]:
    """The end points of the pre-cracks of the run's case.yaml (a 3D one's four corners), or
    None; and each end of a segment (a 2D pre-crack, or a 3D one's straight front seen in
    the xy plane is not one: none there) with the pre-crack's direction out of that end,
    deg from +x: ``[(point (d,), angle), ...]``."""
    import yaml

    try:
        case = yaml.safe_load((run_dir / "case.yaml").read_text())
        points, ends = [], []
        for c in case.get("geometry", {}).get("cracks", []) or []:
            p = np.asarray(c["points"], dtype=float)
            if p.shape[0] == 2:
                points += list(p)
                for a, b in ((p[0], p[1]), (p[1], p[0])):
                    ends.append((b, math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))))
            else:
                points += [*p, p[1] + p[2] - p[0]]
        starts = np.array(points, dtype=float).reshape(-1, dim)
    except (OSError, ValueError, TypeError, KeyError, AttributeError, IndexError, yaml.YAMLError):
        return None, []
    return (starts if starts.size else None), ends


def _pre_crack(ends: list, start: np.ndarray, horizon: float) -> tuple | None:
    """The pre-crack end of ``ends`` (:func:`_starts`) within a horizon of a crack's
    ``start``, the nearest, or None: the end the crack kinked from."""
    near = [(float(np.linalg.norm(np.asarray(p[:2]) - start[:2])), p, a) for p, a in ends]
    near = [e for e in near if e[0] <= horizon]
    if not near:
        return None
    _, p, a = min(near, key=lambda e: e[0])
    return p, a


def _relative(angle: float, ref: float) -> float:
    """``angle`` - ``ref`` in (-180, 180], deg."""
    return (angle - ref + 180.0) % 360.0 - 180.0


def _spread(values: list[float | None]) -> float | None:
    """Largest minus smallest of the angles (deg) given, across the +-180 seam."""
    given = [v for v in values if v is not None]
    if len(given) < 2:
        return 0.0 if given else None
    rel = [_relative(v, given[0]) for v in given]
    return max(rel) - min(rel)


def _median_relative(values: list[float | None], ref: float) -> float | None:
    """The median of the angles given (deg) relative to ``ref``, in (-180, 180]; None where
    none is given."""
    given = [_relative(v, ref) for v in values if v is not None]
    return float(np.median(given)) if given else None


def _matched(cracks: list[crack_path.Crack], ref: crack_path.Crack):
    """The crack of ``cracks`` sharing most particles with ``ref``, or None."""
    best, shared = None, 0
    for c in cracks:
        n = np.intersect1d(c.particles, ref.particles).size
        if n > shared:
            best, shared = c, n
    return best


def report(data: dict, start: list[float] | None, at: list[float] | None) -> dict:
    """The cracks of :func:`read_run`'s ``data`` and their sensitivity (module docstring), as
    a mapping (what ``--json`` prints)."""
    h, spacing = data["horizon"], data["spacing"]
    starts = np.array([start]) if start is not None else data["starts"]
    at = at if at is not None else [k * h for k in AT_HORIZONS]
    points, damage = data["points"], data["damage"]
    if points is None:
        cracks = data["cracks"]
    else:
        cracks = crack_path.extract(points, damage, spacing, h, starts=starts)
    by_threshold = {}
    if points is not None:
        for t in crack_path.THRESHOLDS:
            by_threshold[t] = crack_path.extract(points, damage, spacing, h, t, starts=starts)
    out = []
    for c in cracks:
        entry = {
            "id": c.id,
            "length": c.length,
            "start": c.start.tolist(),
            "tip": c.main.tip.tolist(),
            "branches": [
                {
                    "branch": p.branch,
                    "from": p.start.tolist(),
                    "tip": p.tip.tolist(),
                    "length": p.length,
                    "direction": crack_path.secant(p, p.distance[-1]),
                }
                for p in c.paths
            ],  # fmt: skip
            "secant": [crack_path.secant(c.main, s) for s in at],
        }
        if points is not None:
            rows = []
            for t, found in by_threshold.items():
                match = c if t == crack_path.CRACK_DAMAGE else _matched(found, c)
                row = {
                    "threshold": t,
                    "length": None if match is None else match.length,
                    "tip": None if match is None else match.main.tip.tolist(),
                    "secant": [
                        None if match is None else crack_path.secant(match.main, s) for s in at
                    ],  # fmt: skip
                    "direction": {},
                }
                for r in crack_path.RADII:
                    row["direction"][r] = [
                        None
                        if match is None
                        else crack_path.direction(match.main, points, s, r * h)
                        for s in at
                    ]
                rows.append(row)
            entry["sensitivity"] = rows
            angles = [[row["direction"][r][k] for row in rows for r in crack_path.RADII]
                      for k in range(len(at))]  # fmt: skip
            entry["spread"] = [_spread(a) for a in angles]
        pre = _pre_crack(data.get("ends") or [], c.start, h) if start is None else None
        if pre is not None:
            # the kink: the crack's direction from the pre-crack's (deg, counter-clockwise)
            entry["pre_crack"] = {"end": list(map(float, pre[0])), "direction": pre[1]}
            entry["kink_secant"] = [
                None if v is None else _relative(v, pre[1]) for v in entry["secant"]
            ]
            if points is not None:
                entry["kink"] = [_median_relative(a, pre[1]) for a in angles]
        out.append(entry)
    return {
        "source": data["source"],
        "threshold": crack_path.CRACK_DAMAGE,
        "horizon": h,
        "spacing": spacing,
        "from": None if start is None else list(start),
        "at": list(at),
        "thresholds": list(crack_path.THRESHOLDS) if points is not None else [],
        "radii_horizons": list(crack_path.RADII) if points is not None else [],
        "cracks": out,
    }


def _angle(v: float | None) -> str:
    return "-" if v is None else f"{v + 0.0:.1f}"  # + 0.0: no "-0.0"


def text(rep: dict) -> str:
    """The report as lines for a terminal."""
    h = rep["horizon"]
    factor, unit = style.axis_unit(np.array([10.0 * h]), "m")  # the scale of a crack

    def length(v: float | None) -> str:
        return "-" if v is None else f"{v * factor:.4g} {unit}"

    def point(p) -> str:
        return "-" if p is None else "(" + ", ".join(f"{v * factor:.4g}" for v in p) + f") {unit}"

    cracks = rep["cracks"]
    lines = [
        f"{rep['source']}: {len(cracks)} crack{'s' if len(cracks) != 1 else ''} at damage >= "
        f"{rep['threshold']:g} (horizon {length(h)}, dx {length(rep['spacing'])}); angles in "
        "deg from +x, counter-clockwise"
    ]
    at = rep["at"]
    head = "".join(f"{length(s):>11}" for s in at)
    for c in cracks:
        lines.append(
            f"crack {c['id']}: length {length(c['length'])}, from {point(c['start'])} to the "
            f"tip {point(c['tip'])}, {len(c['branches'])} polyline(s)"
        )
        for b in c["branches"][1:]:
            lines.append(
                f"  branch {b['branch']}: {length(b['length'])} from {point(b['from'])} to "
                f"{point(b['tip'])}, at {_angle(b['direction'])} deg"
            )
        lines.append(f"  at distance along the crack:{' ' * 14}{head}")
        lines.append(f"  {'secant from the start':<42}" + "".join(f"{_angle(v):>11}"
                                                              for v in c["secant"]))  # fmt: skip
        if "sensitivity" not in c:
            continue
        lines.append("  local direction (threshold, fitting radius):")
        for row in c["sensitivity"]:
            for r, values in row["direction"].items():
                label = f"    damage >= {row['threshold']:g}, r = {r:g} horizon ({length(r * h)})"
                lines.append(f"{label:<44}" + "".join(f"{_angle(v):>11}" for v in values))
        lines.append(f"  {'spread (largest - smallest)':<42}" + "".join(
            f"{_angle(v):>11}" for v in c["spread"]))  # fmt: skip
        lengths = ", ".join(
            f"{length(row['length'])} (>= {row['threshold']:g})" for row in c["sensitivity"]
        )
        lines.append(f"  length by threshold: {lengths}")
        if "pre_crack" in c:
            pre = c["pre_crack"]
            lines.append(
                f"  kink from the pre-crack (its end {point(pre['end'])}, pointing at "
                f"{_angle(pre['direction'])} deg), counter-clockwise positive:"
            )
            lines.append(f"    {'secant':<40}" + "".join(f"{_angle(v):>11}"
                                                   for v in c["kink_secant"]))  # fmt: skip
            if "kink" in c:
                lines.append(f"    {'local direction, median of the table':<40}" + "".join(
                    f"{_angle(v):>11}" for v in c["kink"]))  # fmt: skip
    if not cracks:
        lines.append("no crack: no particle reaches the threshold in a band longer than a horizon")
    return "\n".join(lines)


def run(run_dir: str, start: str | None, at: str | None, as_json: bool) -> str:
    """What ``perifrac crack`` prints (raises :class:`CaseError` on bad input)."""
    data = read_run(Path(run_dir))
    origin = parse_numbers(start, "--from")
    if origin is not None and len(origin) != data["dim"]:
        raise CaseError("--from", start, f"needs {data['dim']} coordinates (m), comma-separated")
    distances = parse_numbers(at, "--at")
    if distances is not None and not all(v > 0.0 for v in distances):
        raise CaseError("--at", at, "must be positive distances along the crack, m")
    rep = report(data, origin, distances)
    if as_json:
        from perifrac.output.writers import jsonable

        return json.dumps(jsonable(rep), indent=2)
    return text(rep)
