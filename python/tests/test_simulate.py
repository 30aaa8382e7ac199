"""A seeded episode from Python is identical, value for value, to `windarena simulate --csv`."""

import csv
import subprocess

import numpy as np
import pytest

import windarena


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def _python_rows(env, seed, choose):
    obs, info = env.reset(seed=seed)
    infos = [info]
    while True:
        obs, r, term, trunc, info = env.step(choose(info))
        infos.append(info)
        if term or trunc:
            return infos


def _as_csv_row(info):
    row = {"step": info["step"], "time_s": info["time_s"]}
    for i, (last, base) in enumerate(zip(info["last"], info["base_power_last"])):
        row.update(
            {f"ws_{i}": last[0], f"wd_{i}": last[1], f"yaw_{i}": last[2], f"power_{i}": last[3], f"base_power_{i}": base}
        )
    row["farm_power"] = sum(float(p) for p in info["last"][:, 3])
    row["base_farm_power"] = sum(float(b) for b in info["base_power_last"])
    row["reward"] = info["reward"]
    row["wd_frame"] = info["wd_frame"]
    for i, sensed in enumerate(info["sensed"]):
        row[f"sensed_wd_{i}"] = sensed[1]
    return row


@pytest.mark.parametrize("agent,noise,seed", [("pywake", "procedural", 3), ("pywake", "clean", 0), ("greedy", "procedural", 2)])
def test_expert_episode_equals_cli_simulate(cli, tmp_path, agent, noise, seed):
    steps, ws, wd = 30, 6.7, 268.5
    out = tmp_path / "sim.csv"
    subprocess.run(
        [cli, "simulate", "--ws", str(ws), "--wd", str(wd), "--steps", str(steps), "--agent", agent,
         "--noise", noise, "--seed", str(seed), "--csv", str(out)],
        check=True, capture_output=True,
    )
    expected = _read_csv(out)
    env = windarena.FarmEnv(
        noise=noise, seed=seed, episode_steps=steps, inflow={"ws": [ws, ws], "wd": [wd, wd]}
    )
    got = [_as_csv_row(i) for i in _python_rows(env, seed, lambda info: env.expert_action(agent))]
    assert len(got) == len(expected) == steps + 1
    for g, e in zip(got, expected):
        assert list(e) == list(g)  # every column, so that none goes unchecked
        for k, v in e.items():
            assert float(v) == float(g[k]), f"step {e['step']} column {k}: CLI {v}, Python {g[k]!r}"
    if agent == "pywake":
        assert max(abs(float(r["yaw_0"])) for r in expected) > 5  # the expert does steer


@pytest.mark.parametrize(
    "noise,target,seed,ws,wd",
    [("procedural", (20.0, 0.0), 3, 6.5, 270.0), ("clean", (-12.0, 6.0), 1, 6.1, 267.5)],
)
def test_episode_equals_cli_simulate(cli, tmp_path, noise, target, seed, ws, wd):
    steps = 40
    out = tmp_path / "sim.csv"
    subprocess.run(
        [cli, "simulate", "--ws", str(ws), "--wd", str(wd), "--steps", str(steps),
         "--yaw-target=" + ",".join(str(t) for t in target), "--noise", noise,
         "--seed", str(seed), "--csv", str(out)],
        check=True, capture_output=True,
    )
    expected = _read_csv(out)
    env = windarena.FarmEnv(
        noise=noise, seed=seed, episode_steps=steps, inflow={"ws": [ws, ws], "wd": [wd, wd]}
    )
    max_change = env.max_yaw_change_deg

    def toward_target(info):  # the CLI's `--agent target`: full yaw rate toward the target
        yaw = info["last"][:, 2]
        return np.clip((np.asarray(target) - yaw) / max_change, -1.0, 1.0).astype(np.float32)

    got = [_as_csv_row(i) for i in _python_rows(env, seed, toward_target)]
    assert len(got) == len(expected) == steps + 1
    for g, e in zip(got, expected):
        assert list(e) == list(g)
        for k, v in e.items():
            assert float(v) == float(g[k]), f"step {e['step']} column {k}: CLI {v}, Python {g[k]!r}"
