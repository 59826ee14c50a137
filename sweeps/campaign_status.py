"""What a campaign folder's runs have done and what they still cost, as the Markdown table results/STATUS.md keeps.

    python sweeps/campaign_status.py CAMPAIGN_FOLDER [--queue sweeps/campaign.txt [--speeds-from RUNS::SWEEP_DIR]]
    python sweeps/campaign_status.py results/PRESET/runs --results

One row per run folder (a run.json under CAMPAIGN_FOLDER): its status, epochs done of its budget, the CPU of each
of its segments (run.json: where it started and each resume), the seconds per epoch of its last 10 epochs and what
its remaining epochs cost at that speed. With --queue, also a row per queue line that no run folder answers yet (a
folder answers a line when it lies in the line's hydra.sweep.dir and every key=value of its name is one of the
line's overrides; a run folder whose name was cut to a hash answers none), costed at the mean speed of its arm's
runs (the same line but the seed) in the folder and in each --speeds-from folder (committed runs, standing for
runs of SWEEP_DIR), and a last row with the lane time all of it still takes. With --results, the completed runs'
results instead, as a results/<preset>/README.md lists them: the final policy's test, the last 5 evaluations, the
mean of the last 10% (analysis' default final success), the wall time, CPU and commit. It only reads: nothing is
written.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import shlex
import sys
from pathlib import Path, PurePosixPath
from typing import Dict, List, Optional, Sequence

from omegaconf import OmegaConf

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from analysis.stats import final_score  # noqa: E402
from herlab.config import run_name  # noqa: E402

CONF = Path(__file__).resolve().parent.parent / "conf"

RECENT_EPOCHS = 10  # the speed a run's remaining epochs are costed at: its last ones, on the machine it is on now


def metrics_rows(metrics: Path) -> List[Dict[str, str]]:
    """metrics.csv's rows (none when the run has not written one yet)."""
    if not metrics.exists():
        return []
    with open(metrics, newline="") as f:
        return list(csv.DictReader(f))


def seconds_per_epoch(metrics: List[Dict[str, str]], recent: int = RECENT_EPOCHS) -> Optional[float]:
    """The mean wall seconds of the run's last ``recent`` epochs (``metrics``: metrics.csv's rows, whose
    ``wall_s`` is cumulative)."""
    rows = [row for row in metrics if row.get("wall_s")]
    if len(rows) < 2:
        return float(rows[0]["wall_s"]) if rows else None
    window = rows[-(recent + 1):]
    return (float(window[-1]["wall_s"]) - float(window[0]["wall_s"])) / (len(window) - 1)


def cpus(info: dict) -> List[str]:
    """The CPUs of the run's segments, in order, each once (runs before run.json recorded CPUs: "not recorded")."""
    seen: List[str] = []
    for segment in [info] + list(info.get("resumed") or []):
        cpu = segment.get("cpu") or "not recorded"
        capability = segment.get("cpu_capability")
        name = f"{cpu}, {capability}" if capability else cpu
        if name not in seen:
            seen.append(name)
    return seen


def run_rows(campaign: Path) -> List[Dict[str, object]]:
    rows = []
    for info_path in sorted(campaign.rglob("run.json")):
        info = json.loads(info_path.read_text())
        done, planned = int(info.get("epochs_completed") or 0), int(info.get("epochs") or 0)
        metrics = metrics_rows(info_path.parent / "metrics.csv")
        speed = seconds_per_epoch(metrics)
        left = None if speed is None or info.get("status") == "completed" else (planned - done) * speed
        final_test = info.get("final_test") or {}
        rows.append({"run": str(info_path.parent.relative_to(campaign)), "status": info.get("status"),
                     "done": done, "planned": planned, "cpu": "; ".join(cpus(info)), "s_per_epoch": speed,
                     "left_s": left, "final_test": final_test.get("success_rate"),
                     "final_test_episodes": final_test.get("episodes"),
                     "success": [float(row["success_rate"]) for row in metrics if row.get("success_rate")],
                     "wall_s": float(metrics[-1]["wall_s"]) if metrics and metrics[-1].get("wall_s") else None,
                     "commit": (info.get("commit") or "not recorded")[:7]})
    return rows


def overrides(line: str) -> Dict[str, str]:
    """A queue line's key=value overrides, keys without Hydra's + / ++ prefix."""
    pairs = (token.split("=", 1) for token in shlex.split(line) if "=" in token and not token.startswith("-"))
    return {key.lstrip("+"): value for key, value in pairs}


def answers(run: str, line: Dict[str, str]) -> bool:
    """Whether the run folder ``run`` (relative to the campaign folder) is the run of a line with these overrides."""
    folder = PurePosixPath(run)
    if "hydra.sweep.dir" not in line or folder.parent != PurePosixPath(line["hydra.sweep.dir"]):
        return False
    pairs = [part.split("=", 1) for part in folder.name.split(",")]
    return all(len(pair) == 2 and line.get(pair[0].lstrip("+")) == pair[1] for pair in pairs)


def queued_lines(queue: Path, rows: List[Dict[str, object]]) -> List[Dict[str, str]]:
    """The overrides of the queue's lines (one run each) that no run folder answers: the runs not started."""
    lines = [overrides(line) for line in queue.read_text().splitlines() if line.strip() and not line.startswith("#")]
    return [line for line in lines if not any(answers(str(r["run"]), line) for r in rows)]


def default_exclude_keys() -> List[str]:
    """The keys herlab leaves out of run folder names when a line gives none (conf/config.yaml)."""
    return list(OmegaConf.load(CONF / "config.yaml").hydra.job.config.override_dirname.exclude_keys)


def folder_name(line: Dict[str, str], default_excluded: Sequence[str] = ()) -> str:
    """The run folder a line's run will have: its sweep dir, then herlab's run name of its overrides (sorted, as
    Hydra's override_dirname, less hydra's keys and the exclude_keys the line gives, else ``default_excluded``)."""
    given = line.get("hydra.job.config.override_dirname.exclude_keys")
    excluded = given.strip("[]").split(",") if given is not None else default_excluded
    pairs = sorted(f"{key}={value}" for key, value in line.items()
                   if not key.startswith("hydra.") and key not in excluded)
    return f"{line.get('hydra.sweep.dir', '.')}/{run_name(','.join(pairs), line.get('seed', '?'))}"


def arm(run: str) -> str:
    """A run folder's path less the seed that :func:`herlab.config.run_name` puts last in its name."""
    return re.sub(r"(^|,|/)seed=[^,/]*$", r"\1", run)


def arm_seconds_per_epoch(folder: str, rows: Sequence[Dict[str, object]]) -> Optional[float]:
    """What an epoch of the queued run ``folder`` is expected to cost: the mean, over the runs of its arm (the same
    path but the seed), of their seconds per epoch over all their epochs so far."""
    speeds = [float(r["wall_s"]) / int(r["done"]) for r in rows
              if r["wall_s"] and int(r["done"]) > 0 and arm(str(r["run"])) == arm(folder)]
    return sum(speeds) / len(speeds) if speeds else None


def runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def hours(seconds: Optional[float]) -> str:
    return "—" if seconds is None else f"{seconds / 3600:.1f} h"


def table(rows: List[Dict[str, object]], queued: Sequence[Dict[str, str]] = (),
          speed_rows: Sequence[Dict[str, object]] = ()) -> str:
    """One row per run folder, then one per queued line (costed at its arm's speed in ``rows`` and ``speed_rows``),
    then what all of it costs."""
    out = ["| run | status | epochs | CPU | s per epoch (last 10; queued: its arm's mean) | left at that speed | "
           "final test |", "| --- | --- | ---: | --- | ---: | ---: | ---: |"]
    left = [r["left_s"] for r in rows if r["status"] != "completed"]
    for r in rows:
        speed = "—" if r["s_per_epoch"] is None else f"{r['s_per_epoch']:.0f}"
        final = "—" if r["final_test"] is None else f"{r['final_test']:.2f}"
        out.append(f"| {r['run']} | {r['status']} | {r['done']} of {r['planned']} | {r['cpu']} | {speed} | "
                   f"{hours(r['left_s'])} | {final} |")
    default_excluded = default_exclude_keys() if queued else []
    for line in queued:
        folder = folder_name(line, default_excluded)
        epochs = int(line["budget.epochs"]) if "budget.epochs" in line else None
        speed = arm_seconds_per_epoch(folder, [*rows, *speed_rows])
        cost = None if speed is None or epochs is None else speed * epochs
        left.append(cost)
        out.append(f"| {folder} | queued | 0 of {epochs or '—'} | — | "
                   f"{'—' if speed is None else f'{speed:.0f}'} | {hours(cost)} | — |")
    if left:
        known = [s for s in left if s is not None]
        unknown = f" and {runs(len(left) - len(known))} without a speed" if len(known) < len(left) else ""
        out.append(f"| all that is left: {runs(len(left))} | | | | | {hours(sum(known))} of lane time{unknown} | |")
    return "\n".join(out)


def results_table(rows: List[Dict[str, object]]) -> str:
    """The completed runs, a row each: what a results/<preset>/README.md shows of them."""
    out = ["| run | status | final test (the final policy) | test success, last 5 evaluations | last 10% of "
           "evaluations | wall time | CPU; commit |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        if r["status"] != "completed":
            continue
        final = ("—" if r["final_test"] is None
                 else f"{r['final_test']:g} over {r['final_test_episodes']} episodes")
        last = ", ".join(f"{v:g}" for v in r["success"][-5:]) or "—"
        mean = f"{final_score(r['success']):.3f}" if r["success"] else "—"
        wall = "—" if r["wall_s"] is None else f"{r['wall_s']:,.0f} s"
        out.append(f"| {PurePosixPath(str(r['run'])).name} | completed, {r['done']} epochs | {final} | {last} | "
                   f"{mean} | {wall} | {r['cpu']}; {r['commit']} |")
    return "\n".join(out)


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("campaign", type=Path, help="the folder the lanes run in")
    parser.add_argument("--queue", type=Path, help="the queue the lanes take their lines from")
    parser.add_argument("--results", action="store_true", help="the completed runs' results instead")
    parser.add_argument("--speeds-from", action="append", default=[], metavar="FOLDER::SWEEP_DIR",
                        help="more runs whose speeds cost the queued lines: FOLDER's runs (e.g. the committed "
                             "results/PRESET/runs) stand for runs of the queue's hydra.sweep.dir SWEEP_DIR")
    args = parser.parse_args(argv)
    if not args.campaign.is_dir():
        print(f"campaign_status: {args.campaign} is not a folder", file=sys.stderr)
        return 2
    rows = run_rows(args.campaign)
    if args.results:
        print(results_table(rows))
        return 0
    speed_rows = []
    for given in args.speeds_from:
        folder, _, sweep_dir = given.partition("::")
        if not Path(folder).is_dir() or not sweep_dir:
            print(f"campaign_status: --speeds-from {given!r}: expected FOLDER::SWEEP_DIR with FOLDER a folder",
                  file=sys.stderr)
            return 2
        speed_rows += [{**row, "run": f"{sweep_dir}/{row['run']}"} for row in run_rows(Path(folder))]
    # a run both here and among the committed ones counts once
    here = {r["run"] for r in rows}
    speed_rows = [row for row in speed_rows if row["run"] not in here]
    print(table(rows, queued_lines(args.queue, rows) if args.queue else (), speed_rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
