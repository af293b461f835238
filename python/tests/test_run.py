"""biped.run and the registry against the CLI: same trace hashes and summaries, the trace's
numpy columns equal to trace.csv, errors as ValueError with the core's message."""

import csv
import json
import threading

import numpy as np
import pytest

import biped

CASES = [
    ("paper", 3.0, []),
    ("rough-steps", 2.5, ["kv=1.2", "seed=7"]),
    ("flat", 2.0, ["e=0.5:push=20,0,0.1", "e=1:vdes=0.8"]),
]


@pytest.mark.parametrize("preset,duration,sets", CASES)
def test_summary_and_hash_equal_the_clis(cli, tmp_path, preset, duration, sets):
    args = ["run", "--preset", preset, "--duration", str(duration), "--out", str(tmp_path)]
    for s in sets:
        args += ["--set", s]
    want, _, _ = cli.run(*args)
    got = biped.run(preset, duration=duration, sets=sets)
    assert got.trace_hash == want["trace_hash"]
    want.pop("figures")
    assert got.summary == want
    assert got.link == want["link"]


def test_numpy_columns_equal_trace_csv(cli, tmp_path):
    cli.run("run", "--preset", "rough-steps", "--duration", "2", "--out", str(tmp_path))
    with open(tmp_path / "trace.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    r = biped.run("rough-steps", duration=2)
    assert list(r.trace) == header == [c["name"] for c in biped.trace_columns()]
    for i, name in enumerate(header):
        col = r.trace[name]
        text = [row[i] for row in body]
        assert len(col) == len(text), name
        if name == "support":
            assert col.tolist() == text
        elif col.dtype == np.bool_:
            assert col.astype(int).tolist() == [int(t) for t in text], name
        else:
            assert col.dtype == np.float64
            # Shortest round-trip text on both sides: every bit must agree.
            assert np.array_equal(col, np.array([float(t) for t in text]), equal_nan=True), name
    df = r.to_pandas()
    assert list(df.columns) == header and len(df) == len(body)


@pytest.mark.parametrize(
    "kwargs,cli_args",
    [
        ({"sets": ["nokey=1"]}, ["--set", "nokey=1"]),
        ({"sets": {"kv": 99}}, ["--set", "kv=99"]),
        ({"sets": ["kv"]}, ["--set", "kv"]),
        ({"link_or_preset": "no-such-preset"}, ["--preset", "no-such-preset"]),
        ({"duration": -1.0}, ["--duration", "-1"]),
    ],
)
def test_bad_input_raises_value_error_with_the_cores_message(cli, kwargs, cli_args):
    with pytest.raises(ValueError) as e:
        biped.run(**kwargs)
    message = str(e.value)
    assert message
    _, err, code = cli.run("run", *cli_args, ok=False)
    assert code == 2
    # The CLI prefixes the flag ("--set ", "--"); the core's message is the same.
    assert message in err, (message, err)


def test_params_are_the_registry(cli):
    import subprocess

    p = biped.params()
    text = subprocess.run([cli.path, "params"], capture_output=True, text=True, check=True).stdout
    keys = [line.split()[0] for line in text.splitlines() if line.strip()]
    assert [x["key"] for x in p] == keys
    vdes = next(x for x in p if x["key"] == "vdes")
    assert vdes["default"] == "0.7" and vdes["unit"] == "m/s" and vdes["applies"] == "live"
    terrain = next(x for x in p if x["key"] == "terrain")
    assert terrain["kind"] == "choice" and "steps" in terrain["choices"]
    assert biped.value("rough-steps", "terrain") == "steps"
    assert "paper" in biped.presets()


def test_sweep_rows_equal_results_jsonl(cli, tmp_path):
    import json

    spec = {"preset": "flat", "axes": [{"key": "kv", "values": [0.8, 1.2]}], "duration": 2}
    out, _, _ = cli.run(
        "sweep", "--preset", "flat", "--axis", "kv=0.8,1.2", "--duration", "2",
        "--set", "vdes=0.6", "--out", str(tmp_path), "--jobs", "2",
    )
    got = biped.sweep(spec, sets=["vdes=0.6"], jobs=2)
    with open(tmp_path / "results.jsonl") as f:
        rows = [json.loads(line) for line in f]
    assert got["rows"] == rows
    for k in ("runs", "cells", "valid", "successes", "success_fraction", "fingerprint"):
        assert got[k] == out[k], k
    with pytest.raises(ValueError, match="unknown key 'nokey'"):
        biped.sweep({"axes": [{"key": "nokey", "lo": 0, "hi": 1, "n": 2}]})


def test_stability_and_push_recovery_mirror_the_cli(cli):
    want, _, _ = cli.run(
        "stability", "--preset", "flat", "--settle-steps", "6", "--basin-steps", "8",
        "--duration", "3",
    )
    got = biped.stability("flat", settle_steps=6, basin_steps=8, spread_duration_s=3)
    want.pop("wall_s"), got.pop("wall_s")
    assert got == want
    want, _, _ = cli.run(
        "push-recovery", "--preset", "flat", "--phases", "1", "--settle-steps", "3",
        "--walk-after", "2", "--settled-window", "1", "--resolution", "20",
    )
    got = biped.push_recovery(
        "flat", phases=1, settle_steps=3, walk_after_s=2, settled_window_s=1, resolution_ns=20
    )
    want.pop("wall_s"), got.pop("wall_s")
    assert got == want
    with pytest.raises(ValueError, match="phases"):
        biped.push_recovery("flat", phases=0)
    with pytest.raises(ValueError, match="unknown field"):
        biped.push_recovery("flat", nonsense=1)


def test_tune_and_score_mirror_the_cli(cli, tmp_path):
    spec = "free=kv:0.3:2;duration=2;budget=4;popsize=2;seed=3;objective=map=vdes=0.5,0.9"
    want, _, _ = cli.run("tune", "--preset", "paper", "--spec", spec, "--out", str(tmp_path), "--jobs", "2")
    got = biped.tune(
        "kv:0.3:2", "map=vdes=0.5,0.9", 4, "paper", seed=3, popsize=2, duration=2, jobs=1
    )
    with open(tmp_path / "evaluations.jsonl") as f:
        rows = [json.loads(line) for line in f]
    assert got["rows"] == rows, "the evaluations, value for value, for another number of threads"
    for k in ("start_score", "best_score", "heldout_start_score", "heldout_best_score",
              "evaluations", "best_link", "tune_link"):
        assert got[k] == want[k], k
    s = biped.score(got["best_link"], "map=vdes=0.5,0.9", duration=2)
    assert s["score"] == got["best_score"], "scoring the best link gives the best score exactly"
    want_s, _, _ = cli.run("score", "--preset", got["best_link"], "--objective", "map=vdes=0.5,0.9", "--duration", "2")
    want_s.pop("seconds"), s.pop("seconds")
    assert s == want_s
    with pytest.raises(ValueError, match="nokey"):
        biped.tune("nokey", "rough", 4)
    with pytest.raises(ValueError, match="budget"):
        biped.tune("kv", "rough", 0)
    with pytest.raises(ValueError, match="objective"):
        biped.score("paper", "nosuchobjective")


def test_the_gil_is_released_during_a_run():
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count[0]
        biped.run("paper", duration=60, trace=False)
        during = count[0] - before
    finally:
        stop.set()
        t.join()
    # With the GIL held for the whole run the other thread could not count at all.
    assert during > 1000, during
