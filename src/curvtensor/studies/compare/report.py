"""The report of ``curvtensor compare``: ``compare.md`` from a result of
`curvtensor.studies.compare.compute.run`, and `write`, which writes it with ``compare.json`` and
the figures."""

from __future__ import annotations

import json
from pathlib import Path

from ...io.atomic import write_text_atomic
from .figures import plot_convergence, plot_noise
from .recommend import convergence_orders

__all__ = ["report_markdown", "write"]


def _e(v, fmt="{:.2e}") -> str:
    return "–" if v is None else fmt.format(v)


def report_markdown(result: dict) -> str:
    """compare.md: the recommendation per kind of mesh, the goal of issue 6, the vertex-normal
    weightings and one table per mesh, all from ``result`` (`curvtensor.studies.compare.run`)."""
    rec = result["recommendation"]
    lines = ["# curvtensor compare", ""]
    lines += [
        f"{len(result['meshes'])} meshes, our methods {', '.join(result['ours'])}; peers "
        + (", ".join(result["peers"]) if result["peers"] else "none installed")
        + (f" (not installed: {', '.join(result['peers_missing'])})" if result["peers_missing"] else "")
        + f". Errors over interior vertices; `principal` = mean (|Δk1| + |Δk2|) / (2 max(|k1|, |k2|)). Run took {result['seconds']:.0f} s.",
        "",
        "## Which method for which mesh (computed from the tables below)",
        "",
    ]
    for kind, r in rec["kinds"].items():
        if r["best"] is None:
            lines.append(f"- **{r['label']}** ({r['meshes']} meshes): no method has a result on every mesh.")
            continue
        top = ", ".join(f"{k} {v:.2e}" for k, v in r["ranking"][1:4])
        lines.append(
            f"- **{r['label']}** ({r['meshes']} meshes): pick **{r['best']}** (mean principal error "
            f"{r['ranking'][0][1]:.2e}; then {top})."
            + (f" Best of ours: {r['best_ours'] or 'none with a result on every mesh'}." if r["best_ours"] != r["best"] else "")
            + (f" Needing directions (lowest paper eps): {r['best_with_directions']}." if r["best_with_directions"] else "")
            + (f" Fastest: {r['fastest']}." if r["fastest"] else "")
        )
    kinds = list(rec["kinds"])
    if kinds:
        lines += ["", "Mean principal error by kind of mesh (bold: lowest):", "",
                  "| method | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]  # fmt: skip
        by = {k: dict((m, v) for m, v in rec["kinds"][k]["ranking"]) for k in kinds}
        for key in result["ours"] + result["peers"]:
            cells = []
            for k in kinds:
                v = by[k].get(key)
                cells.append("–" if v is None else (f"**{v:.2e}**" if key == rec["kinds"][k]["best"] else f"{v:.2e}"))
            lines.append(f"| {key}{' (peer)' if key in result['peers'] else ''} | " + " | ".join(cells) + " |")
    g = rec["goal"]
    lines += ["", "## The goal of issue 6", ""]
    a = g.get("accuracy")
    if a and a["meshes"]:
        lines.append(
            f"- Accuracy: our best method on each mesh (picked per mesh, after the results) beats every peer on "
            f"{a['ours_best']} of {a['meshes']} clean analytic meshes."
        )
        for name, peer, theirs, mine in a["peer_best"]:
            lines.append(f"  - not on {name}: {peer} {theirs:.2e} vs our best {_e(mine)}")
        fx = g.get("accuracy_fixed")
        if fx and fx["meshes"]:
            methods = ", ".join(f"{kind}: {method}" for kind, method in fx["methods"].items())
            lines.append(
                f"- Accuracy with one method fixed per kind of mesh ({methods}; each the kind's most accurate of "
                f"ours on average): it beats every peer on {fx['ours_best']} of {fx['meshes']} clean analytic meshes."
            )
            for name, peer, theirs, mine in fx["peer_best"]:
                lines.append(f"  - not on {name}: {peer} {theirs:.2e} vs {_e(mine)}")
    else:
        lines.append("- Accuracy: no peers installed, nothing to compare with.")
    s = g.get("speed")
    if s and s["fastest_peer"] and s["taubin_s"] is not None:
        lines.append(
            f"- Speed on {s['mesh']} ({s['n_vertices']} vertices): taubin {s['taubin_s'] * 1e3:.1f} ms, fastest peer "
            f"{s['fastest_peer']} {s['fastest_peer_s'] * 1e3:.1f} ms: taubin is "
            + ("faster than every peer." if s["taubin_faster_than_all"] else "**not** faster than every peer.")
        )
    lines += ["", "## Vertex normals (mean principal error over the clean meshes)", "", "| method | area | angle | max | best |", "|---|---|---|---|---|"]
    for key, by in rec["normals"].items():
        lines.append(f"| {key} | {_e(by.get('area'))} | {_e(by.get('angle'))} | {_e(by.get('max'))} | {rec['normals_best'][key]} |")
    lines += ["", "## Per mesh", ""]
    for m in result["meshes"]:
        lines += [
            f"### {m['name']} ({m['n_vertices']} vertices, mean edge {m['edge']:.3g})",
            "",
            "| method | principal | eps mean | eps max | k1 | k2 | H | K | d1 (deg) | valid | time (ms) |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for key, r in sorted(m["results"].items(), key=lambda kv: (kv[1].get("principal") is None, kv[1].get("principal") or 0)):
            if "error" in r:
                lines.append(f"| {key} | failed: {r['error']} |||||||||| ")
                continue
            name = f"{key} (peer)" if r.get("peer") else key
            lines.append(
                f"| {name} | {_e(r['principal'])} | {_e(r.get('eps_mean'))} | {_e(r.get('eps_max'))} | {_e(r['k1'])} | "
                f"{_e(r['k2'])} | {_e(r['H'])} | {_e(r['K'])} | {_e(r.get('dir_deg'), '{:.2f}')} | {r['valid']:.3f} | "
                f"{r['time_s'] * 1e3:.1f} |"
            )
        lines.append("")
    orders = convergence_orders(result)
    if orders:
        lines += ["", "## Convergence (mean principal error against resolution; p: fitted order, error ~ h^p)", ""]
        for family, c in orders.items():
            edges = " / ".join(f"{h:.3g}" for h in c["edges"])
            lines += [f"**{family}** (mean edge {edges})", "", "| method | errors | p |", "|---|---|---|"]
            ranked = sorted(c["methods"].items(), key=lambda kv: (kv[1]["order"] is None, -(kv[1]["order"] or 0)))
            for key, r in ranked:
                errors = " / ".join(_e(e) for e in r["errors"])
                p = "–" if r["order"] is None else f"{r['order']:+.2f}"
                lines.append(f"| {key}{' (peer)' if key in result['peers'] else ''} | {errors} | {p} |")
            lines.append("")
    lines += _t1_table(result)
    lines += ["![convergence](convergence.png)", "", "![noise](noise.png)", ""]
    return "\n".join(lines)


def _t1_table(result: dict) -> list[str]:
    """The T1 case's section: one table per template, sorted by p99 (lowest first)."""
    from .cases import T1_ABOVE

    lines = ["", "## The MNI152 T1 template (no exact curvature: proxies)", ""]
    if not result.get("t1"):
        return lines + [f"Not run: {result.get('t1_missing') or 'no template'}.", ""]
    lines += [
        f"max(|k1|, |k2|) over the vertices with an estimate; a cortex at this resolution stays below about "
        f"1.5/mm, so vertices above {T1_ABOVE:g}/mm and a high 99th percentile are errors.",
        "",
    ]
    if result.get("t1_missing"):
        lines += [f"Part of the case is missing: {result['t1_missing']}.", ""]
    for m in result["t1"]:
        lines += [
            f"**{m['name']}** ({m['n_vertices']} vertices)",
            "",
            f"| method | > {T1_ABOVE:g}/mm | p99 (1/mm) | with an estimate | time (ms) |",
            "|---|---|---|---|---|",
        ]
        ranked = sorted(m["results"].items(), key=lambda kv: (kv[1].get("p99") is None, kv[1].get("p99") or 0))
        for key, r in ranked:
            name = f"{key} (peer)" if r.get("peer") else key
            if "error" in r:
                lines.append(f"| {name} | failed: {r['error']} ||||")
                continue
            above = "–" if r["above"] is None else f"{100 * r['above']:.3f} %"
            lines.append(f"| {name} | {above} | {_e(r['p99'], '{:.3g}')} | {100 * r['valid']:.1f} % | {r['time_s'] * 1e3:.0f} |")
        lines.append("")
    return lines


def write(result: dict, out_dir) -> list[Path]:
    """Write ``compare.json``, ``compare.md``, ``convergence.png`` and ``noise.png`` into
    ``out_dir`` (created if needed), each atomically; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "compare.json", out / "compare.md", out / "convergence.png", out / "noise.png"]
    write_text_atomic(paths[0], json.dumps(result, indent=1, allow_nan=False) + "\n")
    write_text_atomic(paths[1], report_markdown(result))
    plot_convergence(result, paths[2])
    plot_noise(result, paths[3])
    return paths
