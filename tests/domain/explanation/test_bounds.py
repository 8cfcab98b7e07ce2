"""A researcher's template cannot make a render hang or eat memory: each bound is a
``TemplateProblem`` naming the template.  The attacks are sized so that, unbounded, they
finish quickly (they would only print too much or compute a huge number)."""

from __future__ import annotations

import pytest

from trustscout.domain.explanation.render import Explainer, TemplateProblem

ATTACKS = {
    "range": ("{% for i in range(100000) %}{% endfor %}ok", "range() of 100,000 numbers; at most 1,000"),
    "nested_loops": (
        "{% for i in range(1000) %}{% for j in range(1000) %}{% endfor %}{% endfor %}ok",
        "more than 20,000 steps",
    ),
    "repetition": ("{{ ('x' * 20000000)|length }}", "20,000,000 characters or items; at most 10,000"),
    "doubling": (
        "{% set ns = namespace(s='x') %}{% for i in range(16) %}{% set ns.s = ns.s ~ ns.s %}"
        "{% endfor %}{{ ns.s|length }}",
        "16,384 characters or items",
    ),
    "list_growth": ("{{ ([0] * 9000 + [1] * 9000)|length }}", "18,000 characters or items"),
    "power": ("{{ (9 ** 99999) % 7 }}", "more than 4,096 bits"),
    "padding": ("{{ 'x'|center(5000000)|length }}", "width or count of 5,000,000"),
    "method_padding": ("{{ 'x'.ljust(5000000)|length }}", "width or count of 5,000,000"),
    "format_width": ("{{ ('%05000000d' % 1)|length }}", "width or count of 5,000,000"),
    "replace": ("{% set a = 'x' * 5000 %}{{ a|replace('x', a)|length }}", "25,005,000 characters"),
    "output": ("{% for i in range(1000) %}0123456789abcdef{% endfor %}", "rendered text is longer than 10,000"),
}


@pytest.mark.parametrize("name", sorted(ATTACKS))
def test_a_template_that_asks_for_too_much_is_a_problem_naming_it(name):
    source, bound = ATTACKS[name]
    explainer = Explainer({name: source})
    with pytest.raises(TemplateProblem) as exc:
        explainer.render(name, {})
    assert exc.value.template_id == name
    assert str(exc.value).startswith(f"template {name!r}: ") and bound in str(exc.value)


def test_ordinary_texts_render_and_python_errors_are_problems_naming_the_template():
    text = Explainer({"t": (
        "{% for s in sensors %}{{ s.name|upper }} {{ '%.1f' % (s.p * 100) }}%{{ ', ' if not loop.last }}"
        "{% endfor %} — {{ ['a', 'b']|join(' and ') }}, {{ 2 ** 10 }}, {{ 'ab' * 3 }}, "
        "{{ '{:>4}'.format(7) }}, {{ '{:,}'.format(25000) }}, {{ '%d'|format(123456) }}"
    )}).render("t", {"sensors": [{"name": "camera", "p": 0.95}, {"name": "nbc", "p": 0.9}]})
    assert text == "CAMERA 95.0%, NBC 90.0% — a and b, 1024, ababab, 7, 25,000, 123456"
    with pytest.raises(TemplateProblem, match=r"template 'div': ZeroDivisionError"):
        Explainer({"div": "{{ 1 / 0 }}"}).render("div", {})
