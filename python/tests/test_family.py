"""The model family from Python: presets, the family's keywords, string stability, refusals."""

import pytest

import platoon


def test_presets_give_the_documented_string_stability():
    assert platoon.frequency(preset="acc", n=10)["string_stable"] is False
    assert platoon.frequency(preset="ploeg-cacc", n=10)["string_stable"] is True


def test_options_given_with_a_preset_override_it():
    # The acc gains are string stable above the minimum headway of about 3.2 s.
    r = platoon.frequency(preset="acc", headway=3.3, n=5)
    assert r["model"]["headway"] == 3.3
    assert r["string_stable"] is True


def test_simulate_takes_the_family_keywords():
    r = platoon.simulate(plant="lag", tau=0.2, gx=0.5, gv=1.2, rho_x=0.2, rho_v=0.2,
                         headway=0.8, look_ahead=2, look_ahead_weights="1,0.5", n=6,
                         t_end=20, dt=10)
    assert r["status"] == "completed"


@pytest.mark.parametrize("kwargs, field", [
    (dict(feedforward=True), "feedforward"),
    (dict(order=2, headway=1.0), "headway"),
    (dict(topology="circular", plant="lag"), "plant"),
    (dict(look_ahead=4), "look_ahead"),
])
def test_undefined_combinations_are_value_errors(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field} = "):
        platoon.simulate(n=5, t_end=1, **kwargs)


def test_paper_only_commands_refuse_other_members():
    with pytest.raises(ValueError, match="covers the paper's member"):
        platoon.waves(preset="acc", n=5)


def test_transient_measures_members_without_headway():
    with pytest.raises(ValueError, match="^headway = 1.5 is invalid"):
        platoon.transient(preset="acc", n=5)
    r = platoon.transient(plant="lag", tau=0.2, n=10)
    assert r["predicted"] is None
    assert "plant" in r["prediction_reason"]
    assert r["measured"]["converged"]
    assert r["measured"]["total_abs_error"] > 0


def test_frequency_of_a_family_member_gives_its_bode_table():
    r = platoon.frequency(preset="acc", n=6, vehicles="all", output="gamma",
                          omega="0.01:10:30")
    assert r["output"] == "gamma"
    assert r["mag"].shape == (30, 6)
    assert r["string_stable"] is False
    g = platoon.frequency(preset="ploeg-cacc", n_list="10,20,40")
    assert g["growth"]["class"] == "bounded"


def test_stability_of_a_family_member_comes_from_its_poles():
    r = platoon.stability(preset="ploeg-cacc", n=8)
    assert r["stable"] is True
    assert r["conditions"] is None or "conditions" not in r or r["conditions"] is None
