"""The report of a scenario: one self-contained HTML file, a Markdown file and CSVs.

Per plant: the trajectories of every controller on a typical seed, the distribution of the
primary metric across seeds (median, quartiles, success rates, failures), the paper's result
beside ours where the paper gives one (the paper's figures are referenced by number and caption
values: its image files are not available), and at the end each controller's settings as the
runs recorded them.  One colour per controller throughout.  Figures are drawn with matplotlib's
Agg backend, embedded in the HTML as base64 PNG (readable offline, no scripts) and written as
PNG files for the Markdown.

Typical seed: the scenario's ``typical_seed``, else the seed at which the first controller's
primary metric is the median over its seeds (the lower median; failed runs count as the worst).

Files: ``report.html``, ``report.md``, ``figures/*.png``, ``runs.csv`` (one row per run:
status and every metric), ``summary.csv`` (per plant and controller, :mod:`.summary`),
``settings.csv`` and ``keys.csv`` (each run's configuration hash, which
``ideomotor-ctrl compare --check`` compares with the scenario's).  Wall times go to
``runs/timings.csv`` in the run store, never beside the report: they differ between two
identical sweeps.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from pathlib import Path

import numpy as np

from .scenario import Scenario, metric_names
from .store import ResultStore
from .summary import (
    burst_threshold,
    cells,
    collect,
    header,
    runs_table,
    standings,
    summarise,
    typical_seed,
)

ZOOM = 300  # ticks shown in the close-up panel


def colours(labels: list[str]) -> dict[str, str]:
    """One colour per controller label, in scenario order (matplotlib's tab10)."""
    tab10 = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
             "#7f7f7f", "#bcbd22", "#17becf"]
    return {lab: tab10[i % len(tab10)] for i, lab in enumerate(labels)}


# --- figures ---------------------------------------------------------------------------------
def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buf.getvalue()


def _stride(n: int, points: int = 2000) -> int:
    return max(1, n // points)


def trajectory_figure(plant, runs: dict[str, tuple[dict, dict]], cols: dict[str, str]) -> bytes:
    """y and r (whole run and the last ticks), u, and the sliding index if the scenario has one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    window = plant.metrics["window"]
    n_panels = 4 if window > 0 else 3
    fig, axes = plt.subplots(n_panels, 1, figsize=(8, 2.0 * n_panels + 0.6))
    r_all = None
    n_all = max(len(a["r"]) for a, _ in runs.values())
    z = slice(max(0, n_all - ZOOM), n_all)
    u_ok = []
    for lab, (arrays, meta) in runs.items():
        y, u, r = arrays["y"][:, 0], arrays["u"][:, 0], arrays["r"][:, 0]
        s = _stride(len(y))
        k = np.arange(len(y))
        tag = lab if meta["status"] == "finished" else f"{lab} ({meta['status']} at {len(y)})"
        axes[0].plot(k[::s], y[::s], color=cols[lab], lw=0.8, label=tag)
        axes[1].plot(k[z], y[z], color=cols[lab], lw=1.0)
        axes[2].plot(k[::s], u[::s], color=cols[lab], lw=0.6)
        u_ok.append(u[np.isfinite(u)])
        if window > 0 and meta["status"] == "finished":
            d = plant.metrics["delay"]
            e = np.abs(r[: len(r) - d] - y[d:]) if d else np.abs(r - y)
            if len(e) >= window:
                c = np.concatenate([[0.0], np.cumsum(e)])
                idx = (c[window:] - c[:-window]) / window
                ki = np.arange(window - 1 + d, window - 1 + d + len(idx))
                si = _stride(len(idx))
                axes[3].semilogy(ki[::si], np.maximum(idx[::si], 1e-12), color=cols[lab], lw=1)
        if r_all is None or len(r) > len(r_all):
            r_all = r
    if r_all is not None:
        k = np.arange(len(r_all))
        s = _stride(len(r_all))
        axes[0].plot(k[::s], r_all[::s], "k--", lw=0.7, label="reference")
        axes[1].plot(k[z], r_all[z], "k--", lw=0.8)
        axes[1].set_xlim(z.start, z.stop)
        lo, hi = float(r_all.min()), float(r_all.max())
        pad = max(0.5 * (hi - lo), 0.5)
        for ax in axes[:2]:
            ax.set_ylim(lo - pad, hi + pad)
    u_ok = np.concatenate(u_ok) if u_ok else np.zeros(0)
    if u_ok.size:
        lo, hi = np.percentile(u_ok, [0.5, 99.5])
        pad = max(0.2 * (hi - lo), 1e-3)
        axes[2].set_ylim(lo - pad, hi + pad)
    axes[0].set_ylabel("y")
    axes[0].legend(fontsize=7, loc="upper right", ncol=2)
    axes[1].set_ylabel(f"y, last {ZOOM} ticks")
    axes[2].set_ylabel("u (applied)")
    if window > 0:
        axes[3].set_ylabel(f"index, {window} ticks")
    axes[-1].set_xlabel("tick")
    fig.tight_layout()
    return _png(fig)


def distribution_figure(plant, metas: list[dict], controllers, cols: dict[str, str]) -> bytes:
    """The primary metric of every seed per controller (log scale), failures on top."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    primary = plant.metrics["primary"]
    fig, ax = plt.subplots(figsize=(8, 3.2))
    labels = [c.label for c in controllers if c.runs_on(plant.label)]
    finite_all = [m["metrics"][primary] for m in metas
                  if m["task"]["plant"]["label"] == plant.label
                  and math.isfinite(m["metrics"][primary]) and m["metrics"][primary] > 0]
    top = 10 * max(finite_all) if finite_all else 1.0
    bottom = min(finite_all) / 10 if finite_all else 1e-3
    for i, lab in enumerate(labels):
        vals = np.array([m["metrics"][primary] for m in metas
                         if m["task"]["plant"]["label"] == plant.label
                         and m["task"]["controller"]["label"] == lab], dtype=float)
        ok = vals[np.isfinite(vals)]
        ok = np.maximum(ok, bottom)
        jitter = np.linspace(-0.15, 0.15, max(len(ok), 1))[: len(ok)]
        ax.scatter(i + jitter, ok, s=14, color=cols[lab], alpha=0.8, zorder=3)
        if len(ok):
            ax.boxplot([ok], positions=[i], widths=0.5, showfliers=False, zorder=2,
                       medianprops={"color": "k"})
        n_fail = int(np.sum(~np.isfinite(vals)))
        if n_fail:
            ax.scatter([i], [top], marker="x", s=40, color=cols[lab], zorder=3)
            ax.annotate(f"{n_fail} failed", (i, top), textcoords="offset points",
                        xytext=(6, -3), fontsize=7)
    for thr in plant.metrics["success"]:
        ax.axhline(thr, color="0.6", lw=0.6, ls=":")
    if "value" in plant.paper:
        ax.axhline(float(plant.paper["value"]), color="k", lw=0.8, ls="--",
                   label=f"paper ({plant.paper.get('figure', '')}, one draw)")
        ax.legend(fontsize=7, loc="lower right")
    ax.set_yscale("log")
    ax.set_ylim(bottom, top * 3)
    ax.set_xticks(range(len(labels)), labels, fontsize=8)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_ylabel(primary)
    fig.tight_layout()
    return _png(fig)


# --- writing ---------------------------------------------------------------------------------
def write_report(scenario: Scenario, store: ResultStore, *, out: str | Path | None = None,
                 command: str = "") -> list[Path]:
    """Write the report files of ``scenario`` from ``store``; returns their paths."""
    out = Path(out) if out is not None else store.directory
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    metas, missing = collect(scenario, store)
    cols = colours([c.label for c in scenario.controllers])
    written = []

    written.append(_csv(out / "runs.csv", *runs_table(metas, scenario.report["diverged"])))
    written.append(_csv(out / "keys.csv", ["key", "config_hash"],
                        [[m["key"], m["task"]["config_hash"]] for m in metas]))
    summary = summarise(scenario, metas)
    if summary:
        written.append(_csv(out / "summary.csv", list(summary[0].keys()),
                            [[repr(v) if isinstance(v, float) else v for v in r.values()]
                             for r in summary]))
    store.runs.mkdir(parents=True, exist_ok=True)
    _csv(store.runs / "timings.csv",
                        ["plant", "controller", "seed", "seconds_build", "seconds_run",
                         "us_per_tick"],
                        [[m["task"]["plant"]["label"], m["task"]["controller"]["label"],
                          m["task"]["seed"], f"{m['seconds_build']:.4f}",
                          f"{m['seconds_run']:.4f}",
                          f"{1e6 * m['seconds_run'] / max(m['end_tick'], 1):.1f}"]
                         for m in metas])
    settings = _settings(scenario, metas)
    written.append(_csv(out / "settings.csv", ["controller", "plant", "name", "params",
                                               "recorded"], settings))

    sections_html, sections_md = [], []
    for p in scenario.plants:
        pm = [m for m in metas if m["task"]["plant"]["label"] == p.label]
        seed = typical_seed(scenario, p.label, pm)
        runs = {}
        for c in scenario.controllers:
            key = f"{p.label}--{c.label}--seed{seed:04d}" if seed is not None else None
            if key and c.runs_on(p.label) and key in {m["key"] for m in pm}:
                runs[c.label] = store.read(key)
        figs = []
        if runs:
            figs.append((f"{p.label}-trajectories.png", trajectory_figure(p, runs, cols),
                         f"{p.label}: every controller on seed {seed} (typical)"))
        if pm:
            figs.append((f"{p.label}-distribution.png",
                         distribution_figure(p, pm, scenario.controllers, cols),
                         f"{p.label}: {p.metrics['primary']} over {len(scenario.seeds)} seeds"))
        for name, data, _ in figs:
            (figdir / name).write_bytes(data)
            written.append(figdir / name)
        rows_p = [r for r in summary if r["plant"] == p.label]
        table = [header(scenario, p, rows_p), *(cells(scenario, p, r) for r in rows_p)]
        sections_html.append(_plant_html(p, figs, table, seed, cols))
        sections_md.append(_plant_md(p, figs, table, seed))

    ranking = standings(scenario, summary)
    sections_html.insert(0, _standings_html(scenario, *ranking))
    sections_md.insert(0, _standings_md(scenario, *ranking))
    versions = metas[0]["versions"] if metas else {}
    written.append(_write(out / "report.html", _page_html(scenario, sections_html, settings,
                                                         missing, versions, command, len(metas))))
    written.append(_write(out / "report.md", _page_md(scenario, sections_md, settings, missing,
                                                      versions, command, len(metas))))
    return written


def _settings(scenario: Scenario, metas: list[dict]) -> list[list[str]]:
    rows = []
    for c in scenario.controllers:
        for p in scenario.plants:
            if not c.runs_on(p.label):
                continue
            recorded = next((m["settings"] for m in metas
                             if m["task"]["plant"]["label"] == p.label
                             and m["task"]["controller"]["label"] == c.label), {})
            rows.append([c.label, p.label, c.name, json.dumps(c.params_for(p.label),
                                                              sort_keys=True),
                         json.dumps(recorded, sort_keys=True)])
    return rows


def _csv(path: Path, header: list[str], rows: list[list]) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
    return path


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def _burst_text(p) -> str:
    """What the burst column counts, for a plant's meta line ("" where ``settle`` is off)."""
    m, t = p.metrics, burst_threshold(p.metrics)
    if t is None:
        return ""
    return (f"; burst: of the runs ending below {t:g}, those whose mean error over some "
            f"{m['last']} ticks from tick {m['settle']} on was above {m['burst_factor']:g} x "
            f"{t:g} (worst_window)")


def _paper_text(p) -> str:
    if not p.paper:
        return "The paper gives no result for this plant."
    parts = [f"{k}: {v}" for k, v in p.paper.items()]
    return "Paper: " + "; ".join(parts)


def _plant_html(p, figs, table, seed, cols) -> str:
    e = html.escape
    imgs = "".join(
        f'<figure><img alt="{e(cap)}" src="data:image/png;base64,'
        f'{base64.b64encode(data).decode()}"><figcaption>{e(cap)}</figcaption></figure>'
        for _, data, cap in figs)
    head, rows = table[0], table[1:]
    trs = "".join(
        "<tr>" + "".join(
            f'<td><span class="sw" style="background:{cols[r[0]]}"></span>{e(c)}</td>'
            if i == 0 else f"<td>{e(c)}</td>" for i, c in enumerate(r))
        + "</tr>" for r in rows)
    table = (f"<table><tr>{''.join(f'<th>{e(h)}</th>' for h in head)}</tr>{trs}</table>"
             if rows else "<p>No finished runs yet.</p>")
    return (f'<section><h2>{e(p.label)}</h2><p class="meta">plant <code>{e(p.name)}</code> '
            f"{e(json.dumps(p.params))}, {p.steps} ticks, reference {e(json.dumps(p.reference))},"
            f" metric <code>{e(p.metrics['primary'])}</code> "
            f"(last={p.metrics['last']}, delay={p.metrics['delay']}){e(_burst_text(p))}; "
            f"typical seed {seed}</p>"
            f'<div class="paper">{e(_paper_text(p))}</div>{table}'
            f'<div class="figs">{imgs}</div></section>')


_STANDINGS_TEXT = ("Per plant, the controller of the lowest median error (the winner) and each "
                   "controller's median error divided by the winner's (1 for the winner, 2 for "
                   "twice its error; fail: diverged on half its runs or more).")


def _standings_html(scenario, head, rows, said) -> str:
    e = html.escape
    trs = "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in rows)
    items = "".join(f"<li>{e(s)}</li>" for s in said)
    return (f"<section><h2>Standings</h2><p>{e(_STANDINGS_TEXT)}</p><table><tr>"
            f"{''.join(f'<th>{e(h)}</th>' for h in head)}</tr>{trs}</table>"
            + (f"<ul>{items}</ul>" if items else "") + "</section>")


def _standings_md(scenario, head, rows, said) -> str:
    lines = ["## Standings", "", _STANDINGS_TEXT, ""]
    if rows:
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        lines.append("")
    lines += [f"- {s}" for s in said]
    return "\n".join(lines) + "\n"


def _plant_md(p, figs, table, seed) -> str:
    head, rows = table[0], table[1:]
    lines = [f"## {p.label}", "",
             f"Plant `{p.name}` {json.dumps(p.params)}, {p.steps} ticks, reference "
             f"`{json.dumps(p.reference)}`, metric `{p.metrics['primary']}` (last="
             f"{p.metrics['last']}, delay={p.metrics['delay']}){_burst_text(p)}; typical seed "
             f"{seed}.", "",
             _paper_text(p), ""]
    if rows:
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        lines.append("")
    lines += [f"![{cap}](figures/{name})" for name, _, cap in figs]
    return "\n".join(lines) + "\n"


_CSS = """body{font-family:sans-serif;max-width:60em;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;
font-size:.9em;text-align:right}td:first-child,th:first-child{text-align:left}
.sw{display:inline-block;width:.8em;height:.8em;margin-right:.4em}
.paper{background:#f4f4f4;border-left:3px solid #888;padding:.3em .6em;margin:.5em 0}
figure{margin:.5em 0}img{max-width:100%}.meta{color:#555;font-size:.9em}
pre{white-space:pre-wrap;font-size:.8em;background:#f8f8f8;padding:.5em}"""


def _intro(scenario, missing, versions, command, n_runs) -> tuple[str, list[str]]:
    notes = [f"Scenario `{scenario.name}` ({scenario.shown_source}), {n_runs} runs stored, seeds "
             f"{list(scenario.seeds)}; fingerprint {scenario.fingerprint[:12]}."]
    if command:
        notes.append(f"Generated by `{command}`.")
    if missing:
        notes.append(f"{len(missing)} runs are missing (not run yet): {missing[:5]}...")
    notes.append("Metrics are means of |r[k] - y[k + delay]| (the paper's \"L1 error\" as a "
                 "mean); a run that diverged or faulted counts as 'fail' (infinite error) in "
                 "every statistic" + ("; the diverged column also counts the runs whose output "
                                      "runs away at their end (metrics.running_away), their "
                                      "error as measured"
                                      if scenario.report["diverged"] == "running-away" else "")
                 + ". Seed s gives the plant stream 0 of numpy.random.SeedSequence(s).spawn(n) "
                 "and the controller its seed_stream (default 1).")
    vers = ", ".join(f"{k} {v}" for k, v in versions.items())
    return vers, notes


def _page_html(scenario, sections, settings, missing, versions, command, n_runs) -> str:
    e = html.escape
    vers, notes = _intro(scenario, missing, versions, command, n_runs)
    srows = "".join("<tr>" + "".join(f'<td style="text-align:left">{e(c)}</td>' for c in r)
                    + "</tr>" for r in settings)
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>'
            f"{e(scenario.name)}: controller comparison</title><style>{_CSS}</style></head><body>"
            f"<h1>{e(scenario.name)}</h1><p>{e(scenario.description)}</p>"
            + "".join(f"<p class='meta'>{e(n)}</p>" for n in notes)
            + "".join(sections)
            + "<section><h2>Controller settings</h2><table><tr><th>controller</th><th>plant"
              "</th><th>registry name</th><th>parameters</th><th>recorded by the controller"
              f"</th></tr>{srows}</table></section><section><h2>Provenance</h2>"
              f"<p class='meta'>{e(vers)}</p><details><summary>Scenario file</summary><pre>"
              f"{e(scenario.text)}</pre></details></section></body></html>\n")


def _page_md(scenario, sections, settings, missing, versions, command, n_runs) -> str:
    vers, notes = _intro(scenario, missing, versions, command, n_runs)
    lines = [f"# {scenario.name}", "", scenario.description, "", *notes, ""]
    lines += sections
    lines += ["## Controller settings", "", "| controller | plant | registry name | parameters |",
              "|---|---|---|---|"]
    lines += [f"| {r[0]} | {r[1]} | {r[2]} | `{r[3]}` |" for r in settings]
    lines += ["", "Recorded settings of each run (the controller's own report, e.g. a tuning "
              "procedure's outcome) are in `settings.csv`.", "", "## Provenance", "", vers, ""]
    return "\n".join(lines)


__all__ = ["collect", "colours", "metric_names", "runs_table", "summarise", "write_report"]
