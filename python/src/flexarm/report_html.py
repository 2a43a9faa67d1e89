"""The report pages' HTML: Jinja2 templates with autoescape on, so every field a page shows (from
summary.json, sweep.json, a Parquet value, a scenario, a file name) is escaped where it is written.

Python code hands the templates plain values, never HTML. A table cell is a value, or a mapping
``{"text": ..., "href": ...}`` (a link) or ``{"text": ..., "cls": ...}`` (a styled span).
"""

from __future__ import annotations

from typing import Any

import jinja2

_BASE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'"><meta name="viewport" content="width=device-width, initial-scale=1"><title>{{ title }}</title><style>
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:2rem auto;max-width:72rem;padding:0 1rem;color:#222}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85rem;margin:.5rem 0}
td,th{border:1px solid #ccc;padding:.2rem .5rem;text-align:right}th{background:#f3f3f3}
td.l,th.l{text-align:left}
.ok{color:#176b2c;font-weight:600}.marginal{color:#9a6700;font-weight:600}.fail{color:#b3261e;font-weight:600}
.na{color:#666}img{max-width:100%;height:auto;border:1px solid #eee}
pre{background:#f7f7f7;padding:.6rem;overflow:auto;font-size:.8rem}.note{color:#555;font-size:.9rem}
</style></head><body>
{% block body %}{% endblock %}
</body></html>
"""

_MACROS = """
{%- macro cell(c) -%}
{%- if c is mapping and c.href is defined %}<a href="{{ c.href }}">{{ c.text }}</a>
{%- elif c is mapping and c.cls is defined %}<span class="{{ c.cls }}">{{ c.text }}</span>
{%- else %}{{ c }}{% endif -%}
{%- endmacro -%}
{%- macro table(header, rows, left=1) -%}
<table><thead><tr>{% for h in header %}<th{% if loop.index0 < left %} class="l"{% endif %}>{{ h }}</th>{% endfor %}</tr></thead><tbody>
{%- for r in rows %}<tr>{% for c in r %}<td{% if loop.index0 < left %} class="l"{% endif %}>{{ cell(c) }}</td>{% endfor %}</tr>{% endfor -%}
</tbody></table>
{%- endmacro -%}
{%- macro image(img) %}<p><img alt="{{ img.alt }}" src="{{ img.src }}"></p>{% endmacro -%}
"""

_RUN = """{% extends "base" %}{% from "macros" import table, image %}{% block body %}
<h1>flexarm run: {{ name }}</h1>
<p class="note">Folder {{ folder }}; scenario from {{ source }}.</p>
<h2>Summary</h2>
{{ table(["figure", "value", "unit"], summary) }}
{% if provenance %}<p class="note">Run with {{ provenance.tool }} {{ provenance.version }} ({{ provenance.implementation }}{% if provenance.commit and provenance.commit != "?" %}, commit {{ provenance.commit[:12] }}{% endif %}): scenario {{ provenance.scenario }}, {% if provenance.overrides %}overrides {{ provenance.overrides }}{% else %}no overrides{% endif %}; command <code>{{ provenance.command }}</code>.</p>
{% endif -%}
{% for w in warnings %}<p class="marginal">warning: {{ w[0] }}: {{ w[1] }}</p>
{% endfor -%}
<h2>Bandwidth separation</h2>
{% if not_checked is not none -%}
<p class="fail">not checked: {{ not_checked }}</p>
{%- else -%}
<p>Verdict: <span class="{{ overall }}" id="verdict">{{ overall }}</span> (elastic frequency &omega;<sub>e</sub> = {{ elastic_frequency }} rad/s)</p>
{{ table(["check", "verdict", "measured", "requirement", "change"], checks, 5) }}
{%- endif %}
<h2>Linear analysis</h2>
{% if margins -%}
<p class="note">{{ margins_note }}</p>
{{ table(["loop", "gain margin [dB]", "phase crossover [rad/s]", "phase margin [deg]", "gain crossover [rad/s]", "delay margin [s]", "closed loop"], margins) }}
{%- else -%}
<p class="na">not linearised: {{ margins_reason }}</p>
{%- endif %}
{% if linear_image is not none %}{{ image(linear_image) }}{% endif %}
{% for img in linear_extra %}{{ image(img) }}{% endfor %}
<h2>Plots</h2>
{% for img in images %}{{ image(img) }}{% endfor %}
<h2>Scenario</h2>
<pre>{{ scenario_toml }}</pre>
{% endblock %}"""

_SWEEP = """{% extends "base" %}{% from "macros" import table, image %}{% block body %}
<h1>flexarm sweep: {{ name }}</h1>
<p class="note">{{ rows }} of {{ total }} variants of the scenario {{ scenario }}{% if rows != total %} (the sweep is not complete: rerun it to resume){% endif %}; {{ samples }} random draw(s) per grid point, seed {{ seed }}.</p>
<h2>Outcome</h2>
{{ table(["status", "runs"], counts) }}
{% if rms is not none %}<p>RMS error over the runs that ended ok: min {{ rms[0] }}, median {{ rms[1] }}, max {{ rms[2] }} rad.</p>
{% endif -%}
<h2>Swept keys</h2>
{{ table(["key", "kind", "values"], swept, 3) }}
<h2>Maps</h2>
{% if map_note %}<p class="note">{{ map_note }}</p>
{% endif %}{% for img in images %}{{ image(img) }}{% endfor %}
<h2>Worst {{ cases | length }} cases</h2>
{{ table(worst_header, worst_rows, 2) }}
{% for c in cases -%}
<h3 id="case-{{ c.index }}">Case {{ c.index }}: {{ c.status }}</h3>
{% if c.reason %}<p>{{ c.reason }}</p>
{% endif -%}
<p><a download="{{ c.name }}.toml" href="{{ c.href }}">{{ c.name }}.toml</a> — run it with <code>flexarm run {{ c.name }}.toml</code></p>
<details><summary>scenario</summary><pre>{{ c.toml }}</pre></details>
{% endfor -%}
<h2>All runs{% if limited %} (the first {{ limit }}){% endif %}</h2>
<details><summary>table</summary>
{{ table(all_header, all_rows, 1) }}
</details>
{% endblock %}"""

_ENV = jinja2.Environment(loader=jinja2.DictLoader({"base": _BASE, "macros": _MACROS, "run": _RUN, "sweep": _SWEEP}),
                          autoescape=True, undefined=jinja2.StrictUndefined, keep_trailing_newline=True)


def render(page: str, **context: Any) -> str:
    """The page ``"run"`` or ``"sweep"`` with ``context``; every value is escaped."""
    return _ENV.get_template(page).render(**context)
