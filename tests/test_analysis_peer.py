"""A peer's epochs to success thresholds beside herlab's: the file's checks, the table by hand, the report."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from analysis.peer import load_peer, peer_table
from analysis.reference import ReferenceError
from analysis.report import main as analysis_main
from analysis.runs import load_runs, long_table

from test_analysis import make_run

PEERS = Path(__file__).resolve().parent.parent / "analysis" / "references" / "peers"
GOOD = ("source: a peer's figure\nrows:\n"
        "  - {env: fetch_push, variant: {buffer: her}, workers: 8, epochs: 50, epochs_to: {0.5: 13, 0.9: 17}}\n")


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "peer.yaml"
    path.write_text(text)
    return path


def test_the_committed_peer_file_holds_the_reproductions_readings():
    peer = load_peer(PEERS / "her_pytorch.yaml")
    push = next(r for r in peer.rows if r.env == "fetch_push")
    assert (push.workers, push.epochs_to) == (8, {0.5: 13, 0.9: 17})
    assert push.env_steps(13) == 13 * 50 * 2 * 50 * 8  # baselines' schedule: 40,000 env steps an 8-worker epoch
    slide = next(r for r in peer.rows if r.env == "fetch_slide")
    assert slide.epochs_to[0.9] is None and slide.epochs == 200
    reach = next(r for r in peer.rows if r.env == "fetch_reach")
    assert reach.env_steps(1) == 1000  # its epochs of 10 cycles


@pytest.mark.parametrize("row,needle", [
    ("  - {env: fetch_push, variant: {buffer: her}, workers: 8, epochs: 50, epochs_to: {50: 13}}\n",
     "row 1: epochs_to=50 is not allowed: thresholds in (0, 1]"),
    ("  - {env: fetch_push, variant: {buffer: her}, workers: 8, epochs: 50, epochs_to: {0.5: 60}}\n",
     "row 1: epochs_to.0.5=60 is not allowed: an integer from 1 to the peer's epochs (50)"),
    ("  - {env: fetch_push, variant: {buffer: her}, epochs: 50, epochs_to: {0.5: 13}}\n",
     "row 1: workers=None is not allowed"),
    ("  - {env: fetch_push, variant: {buffer: her}, workers: 8, epochs: 50}\n", "row 1: epochs_to=None"),
    ("  - {env: fetch_push, variant: {buffer: her}, workers: 8, epochs: 50, epochs_to: {0.5: 3}, speed: 2}\n",
     "row 1: speed=2 is not allowed: one of the keys"),
])
def test_a_bad_peer_row_is_refused_naming_the_row_and_key(tmp_path, row, needle):
    with pytest.raises(ReferenceError) as err:
        load_peer(write(tmp_path, GOOD + row))
    assert needle in str(err.value) and str(tmp_path / "peer.yaml") in str(err.value)


def three_seeds(root: Path) -> Path:
    sweep = root / "sweep"
    # per epoch (from 1): the median of the three seeds is 0.2, 0.6, 0.95, 1.0
    for seed, success in enumerate([[0.1, 0.5, 0.9, 1.0], [0.2, 0.6, 0.95, 1.0], [0.3, 0.7, 1.0, 1.0]]):
        make_run(sweep, f"seed={seed}", success, seed=seed, steps_per_epoch=40000, budget={"epochs": 4, "workers": 8})
    make_run(sweep, "uniform", [0.0, 0.0, 0.05, 0.05], buffer="uniform", steps_per_epoch=40000,
             budget={"epochs": 4, "workers": 8})
    return sweep


def test_the_median_curves_epochs_and_each_seeds_by_hand(tmp_path):
    sweep = three_seeds(tmp_path)
    peer = load_peer(write(tmp_path, GOOD.replace("0.9: 17", "0.9: 17, 0.99: null") + (
        "  - {env: fetch_push, variant: {buffer: uniform}, workers: 8, epochs: 50, epochs_to: {0.5: 40}}\n"
        "  - {env: fetch_slide, variant: {buffer: her}, workers: 8, epochs: 50, epochs_to: {0.5: 40}}\n")))
    runs = load_runs([sweep])
    table = long_table(runs)
    frame = peer_table(table, {str(r.folder): r.config for r in runs.included}, peer)
    assert "fetch_slide" not in set(frame.env)  # no run of it in this report
    her = frame[frame.variant == "buffer=her"].set_index("threshold")
    assert list(her.epochs) == [2, 3, 4]  # the median curve: 0.6 at epoch 2, 0.95 at 3, 1.0 at 4
    assert list(her.env_steps) == [80000, 120000, 160000]
    assert (her.loc[0.5, "seed_low"], her.loc[0.5, "seed_high"], her.loc[0.5, "reached"]) == (2, 2, 3)
    assert (her.loc[0.9, "seed_low"], her.loc[0.9, "seed_high"]) == (3, 3)
    assert her.loc[0.5, "peer_env_steps"] == 13 * 40000
    assert her.loc[0.5, "steps_ratio"] == pytest.approx(80000 / (13 * 40000))
    assert pd.isna(her.loc[0.99, "peer_epochs"]) and pd.isna(her.loc[0.99, "steps_ratio"])
    uniform = frame[frame.variant == "buffer=uniform"].iloc[0]
    assert pd.isna(uniform.epochs) and uniform.reached == 0 and uniform.runs == 1


def test_the_report_shows_the_peer_table_and_refuses_a_bad_peer_file(tmp_path, capsys):
    sweep = three_seeds(tmp_path)
    peer = write(tmp_path, GOOD + "  - {env: fetch_push, variant: {buffer: uniform}, workers: 8, epochs: 50, "
                               "epochs_to: {0.5: 40}}\n")
    assert analysis_main([str(sweep), "--out", str(tmp_path / "report"), "--peer", str(peer),
                          "--bootstrap-reps", "200"]) == 0
    shown = (tmp_path / "report" / "peer.md").read_text()
    assert "| FetchPush | HER | 0.5 | 13 (520,000 env steps), 8 workers | 2 (80,000 env steps), 8 workers |" \
        in shown, shown
    assert "not within 4 (160,000 env steps)" in shown  # the uniform arm never reaches 0.5
    readme = (tmp_path / "report" / "README.md").read_text()
    assert "Learning speed beside a peer" in readme and f"--peer {peer}" in readme
    bad = write(tmp_path, GOOD.replace("workers: 8", "workers: 0"))
    with pytest.raises(SystemExit) as exit_:
        analysis_main([str(sweep), "--out", str(tmp_path / "bad"), "--peer", str(bad)])
    assert exit_.value.code == 2 and "workers=0 is not allowed" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
