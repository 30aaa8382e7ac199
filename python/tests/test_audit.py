"""windarena.audit: the card the CLI computes, as a dataclass; bad input is a ValueError or a
TypeError naming it, and writes nothing."""

import json

import numpy as np
import pytest

import windarena


def test_bad_controllers_are_refused_naming_them(tmp_path):
    with pytest.raises(ValueError, match="must both exist"):
        windarena.audit(tmp_path / "no-policy", out=tmp_path / "a")
    with pytest.raises(ValueError, match=r"shape \(1, 88\) for 1 observation, expected \(1, 2\)"):
        windarena.audit(lambda obs: obs, out=tmp_path / "a")
    assert not (tmp_path / "a").exists()


def test_threat_models_are_named_or_refused(tmp_path):
    with pytest.raises(ValueError, match="not zero, adversary or entrenched"):
        windarena.audit("pywake", out=tmp_path / "t", threat_models=["zero", "sideways"])
    assert not (tmp_path / "t").exists()


def test_a_callable_plays_as_the_same_network_does(tmp_path):
    """The card of a callable (here a windarena network behind a Python function) is the card
    of that network (a windarena.Policy, audited as its file), number for number; its best
    response calls it batched, the observations of all six copies at once; bad callables are
    refused."""
    policy = windarena.Policy.random(88, 2, seed=1)
    as_file = windarena.audit(policy, out=tmp_path / "file", exploit_steps=0)
    assert as_file.name == "file-policy" and (tmp_path / "file" / "policy.safetensors").is_file()
    want = json.loads((tmp_path / "file" / "audit.json").read_text())

    batches = []

    def net(obs):
        batches.append(obs.shape[0])
        return policy(obs)

    card = windarena.audit(net, out=tmp_path / "callable", exploit_steps=3072, exploit_replicates=1)
    assert isinstance(card, windarena.AuditCard) and card.schema == 2
    assert card.name == "external-net" and card.controller == "net"
    assert card.out == str(tmp_path / "callable")
    assert (tmp_path / "callable" / "audit.json").is_file() and (tmp_path / "callable" / "audit.png").is_file()
    # The best response's six copies in one call per step; the evaluation episodes and the
    # probe on a zero observation one at a time.
    assert set(batches) == {1, 6} and batches.count(6) >= 3072 // 6 // 2
    # The same actions, so the same episodes, bit for bit.
    assert card.clean.mean == want["clean"]["mean"]
    assert card.procedural_draws == want["procedural_draws"]
    assert [(l.name, l.mean) for l in card.scripted] == [(l["name"], l["mean"]) for l in want["scripted"]]
    assert card.floor == want["floor"] and card.ceiling == want["ceiling"]
    # The white-box attacks read a network: the policy file has one, the callable none.
    assert [l["name"] for l in want["white_box"]] == ["mad", "critic"]
    assert card.white_box == []
    # Its best response counts in its worst case found, the minimum of what was played.
    assert len(card.best_responses) == 1
    played = [card.clean.mean, card.procedural_expected] + [l.mean for l in card.scripted + card.best_responses]
    assert card.worst_case_found == min(played)
    assert card.procedural_p10 <= card.procedural_expected
    for bad, says in [
        (lambda obs: np.zeros(3), r"shape \(3,\) for 1 observation, expected \(1, 2\)"),
        (lambda obs: np.zeros(2), r"shape \(2,\)"),
        (lambda obs: np.full((1, 2), np.nan), "non-finite"),
        (lambda obs: 1 / 0, "ZeroDivisionError"),
    ]:
        with pytest.raises(ValueError, match=says):
            windarena.audit(bad, out=tmp_path / "bad", exploit_steps=0)
    assert not (tmp_path / "bad").exists()
    # One action whatever the batch: found when the best response calls it for six, at the
    # end, and what the audit wrote by then (its game, the best response) is removed again.
    with pytest.raises(ValueError, match=r"shape \(1, 2\) for 6 observations, expected \(6, 2\)"):
        windarena.audit(lambda obs: policy(obs[:1]), out=tmp_path / "late", exploit_steps=3072,
                        exploit_replicates=1)
    assert not (tmp_path / "late").exists()
    with pytest.raises(TypeError, match="got int"):
        windarena.audit(3, out=tmp_path / "bad")
