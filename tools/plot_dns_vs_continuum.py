#!/usr/bin/python3
"""The DNS beside the continua against the grain radius R (fem_driver study with a dns mode).

--rows: the study's probes_vs_R.csv (hole,R,boundary,mode,l,sections_from,probe,value,dns,relative),
one row per case, mode and DNS probe. One panel per probe (a window's components "<name>.sigma.." are
left out: its value is sigma11): the DNS in black, every continuum mode (marker) and RVE boundary
(colour) beside it, one line style per hole mesh. The study computes every number; this
script only draws them.
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"relaxed": "tab:blue", "affine": "tab:orange", "periodic": "tab:red", "dem": "tab:green"}
MARKERS = {"database_full": "s", "database_isotropic": "^", "dem": "o"}
STYLES = ["-", "--", ":", "-."]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rows", required=True)
    p.add_argument("--title", default="")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    with open(a.rows, newline="") as f:
        rows = list(csv.DictReader(f))
    probes = [q for q in dict.fromkeys(r["probe"] for r in rows)
              if not ("." in q and q.rsplit(".", 1)[1].startswith(("sigma", "mu")))]
    holes = list(dict.fromkeys(r["hole"] for r in rows))
    if not probes:
        print("plot_dns_vs_continuum: no probe rows in " + a.rows, file=sys.stderr)
        return 1
    columns = min(3, len(probes))
    lines = math.ceil(len(probes) / columns)
    fig, axes = plt.subplots(lines, columns, figsize=(5.0 * columns + 2.5, 3.6 * lines), squeeze=False)
    for k, probe in enumerate(probes):
        ax = axes[k // columns][k % columns]
        for h, hole in enumerate(holes):
            style = STYLES[h % len(STYLES)]
            of = [r for r in rows if r["probe"] == probe and r["hole"] == hole]
            dns = {}
            for r in of:
                if r["mode"] == "dns" and math.isfinite(float(r["value"])):
                    dns[float(r["R"])] = float(r["value"])
            if dns:
                xs = sorted(dns)
                ax.plot(xs, [dns[x] for x in xs], color="k", linestyle=style, marker="o", markersize=5,
                        label=f"DNS ({hole})")
            for boundary in dict.fromkeys(r["boundary"] for r in of):
                for mode in dict.fromkeys(r["mode"] for r in of):
                    if mode == "dns":
                        continue
                    pts = sorted((float(r["R"]), float(r["value"])) for r in of
                                 if r["boundary"] == boundary and r["mode"] == mode and math.isfinite(float(r["value"])))
                    if not pts:
                        continue
                    ax.plot([x for x, _ in pts], [y for _, y in pts], color=COLOURS.get(boundary, "grey"),
                            linestyle=style, marker=MARKERS.get(mode, "x"), markersize=4, linewidth=0.9,
                            markerfacecolor="none" if mode == "database_isotropic" else COLOURS.get(boundary, "grey"),
                            label=f"{mode.replace('database_', '')} {boundary} ({hole})")
        ax.set_xscale("log")
        ax.set_xlabel("grain radius R [m]")
        ax.set_ylabel(probe + (" [Pa]" if probe != "apparent_modulus" else " E [Pa]"))
        ax.set_title(probe)
        ax.grid(True, which="both", alpha=0.3)
    for k in range(len(probes), lines * columns):
        axes[k // columns][k % columns].axis("off")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(0.84, 0.98))
    fig.suptitle(f"DNS against the continua{': ' + a.title if a.title else ''}")
    fig.tight_layout(rect=(0.0, 0.0, 0.84, 0.96))
    fig.savefig(a.out, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
