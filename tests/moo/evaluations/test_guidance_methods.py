"""The guidance methods are objects in one registry: names, plans and dispatch agree."""

from __future__ import annotations

import pytest

from moo.evaluations import guidance as g
from ocp.guidance.laws import CLASSIC_LAWS


def test_the_registry_holds_every_method_once_in_report_order() -> None:
    assert g.METHODS == (
        "nmpc",
        "open-loop-optimal",
        "robust-plan",
        "constant-pitch",
        "max-alpha",
        "altitude-guidance",
        "ground-speed",
        "no-reaction",
    )
    assert len(set(g.METHODS)) == len(g.METHODS)
    assert g.REFERENCE_METHOD == "nmpc"
    assert g.PLAN_METHODS == ("open-loop-optimal", "robust-plan")
    classic = {m.name for m in g.GUIDANCE_METHODS if not m.needs_plan} - {"nmpc"}
    assert classic == set(CLASSIC_LAWS)
    assert all(m.description for m in g.GUIDANCE_METHODS)


def test_an_unknown_method_is_one_error_naming_the_allowed() -> None:
    with pytest.raises(ValueError, match="unknown method 'pid'.*allowed nmpc"):
        g.guidance_method("pid")


def test_plans_are_made_only_for_plan_methods(monkeypatch: pytest.MonkeyPatch) -> None:
    made: list[str] = []

    def builder(name: str):
        return lambda scenario: made.append(name) or f"plan of {name} for {scenario}"

    fakes = {
        m.name: g.GuidanceMethod(m.name, m.fly, m.description, builder(m.name) if m.plan else None)
        for m in g.GUIDANCE_METHODS
    }
    monkeypatch.setattr(g, "_BY_NAME", fakes)
    assert g.make_plans("S", ("nmpc", "ground-speed")) == {}  # type: ignore[arg-type]
    assert made == []
    plans = g.make_plans("S", g.METHODS)  # type: ignore[arg-type]
    assert plans == {n: f"plan of {n} for S" for n in g.PLAN_METHODS}
    assert made == list(g.PLAN_METHODS)


def test_a_plan_method_without_its_plan_is_refused_when_flown() -> None:
    class _Ctx:
        plans: dict = {}

    with pytest.raises(ValueError, match="no plan for 'robust-plan'"):
        g.guidance_method("robust-plan").fly(_Ctx(), None, None)  # type: ignore[arg-type]
