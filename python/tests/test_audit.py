"""windarena.audit: the card the CLI computes, as a dataclass; bad input is a ValueError or a
TypeError naming it, and writes nothing."""

import json
import subprocess

import pytest

import windarena


def test_the_card_of_a_runs_controller_is_the_clis(cli, guarded_run, tmp_path):
    card = windarena.audit(f"{guarded_run}:guarded", exploit_steps=0, out=tmp_path / "py")
    assert isinstance(card, windarena.AuditCard) and card.schema == 1
    assert card.out == str(tmp_path / "py")
    assert (tmp_path / "py" / "audit.json").is_file() and (tmp_path / "py" / "audit.png").is_file()
    out = subprocess.run(
        [cli, "audit", f"{guarded_run}:guarded", "--exploit-steps", "0", "--json",
         "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    want = json.loads(out.stdout)
    assert card.clean.mean == want["clean"]["mean"]
    assert card.procedural_draws == want["procedural_draws"]
    assert [(l.name, l.mean) for l in card.scripted] == [(l["name"], l["mean"]) for l in want["scripted"]]
    assert card.worst_case_found == want["worst_case_found"]
    assert card.floor == want["floor"] and card.ceiling == want["ceiling"]
    # The worst case found is the minimum of what was played.
    played = [card.clean.mean, card.procedural_expected] + [l.mean for l in card.scripted + card.zoo]
    assert card.worst_case_found == min(played)
    assert card.procedural_p10 <= card.procedural_expected


def test_bad_controllers_are_refused_naming_them(tmp_path):
    with pytest.raises(ValueError, match="must both exist"):
        windarena.audit(tmp_path / "no-policy", out=tmp_path / "a")
    with pytest.raises(TypeError, match="callables"):
        windarena.audit(lambda obs: obs, out=tmp_path / "a")
    assert not (tmp_path / "a").exists()


def test_threat_models_are_named_or_refused(tmp_path):
    with pytest.raises(ValueError, match="not zero, adversary or entrenched"):
        windarena.audit("pywake", out=tmp_path / "t", threat_models=["zero", "sideways"])
    assert not (tmp_path / "t").exists()
