"""rdsph.figures — the pictures of rdsph's studies, from their CSV files.

    python3 -m rdsph.figures converge CONVERGE.csv PNG   (rdsph converge)
    python3 -m rdsph.figures pareto ALL.csv PNG          (tools/accuracy-cost)
"""
import csv
import sys


def converge(path, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    fields = list(dict.fromkeys(r["field"] for r in rows))
    for fl in fields:
        mine = [r for r in rows if r["field"] == fl]
        t = max(float(r["time"]) for r in mine)  # the last output time
        pts = sorted((float(r["wall_s"]), float(r["error_percent_of_range"]), float(r["dx"]))
                     for r in mine if float(r["time"]) == t and r["error_percent_of_range"] not in ("nan", "inf"))
        if not pts:
            continue
        line, = ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{fl} at t = {t:g}")
        for w, e, dx in pts:
            ax.annotate(f"dx={dx:g}", (w, e), fontsize=7, color=line.get_color())
        true = [(float(r["wall_s"]), 100 * float(r["true_error"]) / max(1e-300, float(r["error_estimate"]) / (float(r["error_percent_of_range"]) / 100)))
                for r in mine if float(r["time"]) == t and r["true_error"] not in ("nan", "inf")
                and float(r["error_percent_of_range"]) > 0]
        if true:
            ax.loglog([p[0] for p in true], [p[1] for p in true], "x", color=line.get_color(),
                      label=f"{fl}: true error (reference)")
    ax.set_xlabel("wall time of the run (s)")
    ax.set_ylabel("estimated RMS error, % of the field's range")
    ax.set_title("what accuracy costs (rdsph converge)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) != 4 or argv[1] not in ("converge", "pareto"):
        print(__doc__, file=sys.stderr)
        return 2
    {"converge": converge, "pareto": pareto}[argv[1]](argv[2], argv[3])
    return 0



def pareto(path, png):
    """All studies of tools/accuracy-cost: error at the last output time
    against wall time, the cheapest setting per target error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in csv.DictReader(open(path))]
    groups = {}
    for r in rows:
        st = r["study"]
        # the family: annulus-robin-quintic -> annulus-robin, competitive-explicit -> competitive
        parts = st.split("-")
        fam = "-".join(parts[:-1]) if parts[-1] in ("quintic", "wendland2", "wendland4", "cubic",
                                                    "implicit", "explicit") else st
        setting = parts[-1] if fam != st else "quintic"
        key = (fam, r["field"])
        groups.setdefault(key, []).append((setting, r))
    fig, ax = plt.subplots(figsize=(8, 5.5))
    print("| case | field | target | cheapest setting | dx | wall s | error (% of range) |")
    print("|---|---|---|---|---|---|---|")
    marks = {"quintic": "o", "wendland2": "s", "wendland4": "^", "cubic": "v", "implicit": "o",
             "explicit": "x"}
    for (fam, field), items in sorted(groups.items()):
        tmax = max(float(r["time"]) for _, r in items)
        pts = []
        for setting, r in items:
            if float(r["time"]) != tmax:
                continue
            e = float(r["true_error"]) / float(r["error_estimate"]) * float(r["error_percent_of_range"]) \
                if r["true_error"] not in ("nan", "") and float(r["error_estimate"]) > 0 else float(r["error_percent_of_range"])
            if e != e or e <= 0:
                continue
            pts.append((float(r["wall_s"]), e, setting, float(r["dx"])))
        if not pts:
            continue
        color = None
        for setting in sorted(set(p[2] for p in pts)):
            mine = sorted(p for p in pts if p[2] == setting)
            line, = ax.loglog([p[0] for p in mine], [p[1] for p in mine], marks.get(setting, "o") + "-",
                              ms=4, lw=0.7, color=color, label=f"{fam} {field} {setting}")
            color = line.get_color()
        for target in (1.0, 0.3, 0.1):
            ok = sorted((p for p in pts if p[1] <= target), key=lambda p: p[0])
            if ok:
                w, e, s, dx = ok[0]
                print(f"| {fam} | {field} at t = {tmax:g} | {target:g} % | {s} | {dx:g} | {w:.2f} | {e:.3g} |")
            else:
                best = min(pts, key=lambda p: p[1])
                print(f"| {fam} | {field} at t = {tmax:g} | {target:g} % | not reached on the ladder "
                      f"(best {best[1]:.3g} % with {best[2]} at dx = {best[3]:g}, {best[0]:.2f} s) | | | |")
    for target in (1.0, 0.3, 0.1):
        ax.axhline(target, color="gray", lw=0.6, ls=":")
    ax.set_xlabel("wall time of the run (s), 2 cores")
    ax.set_ylabel("error at the last output, % of the field's range\n(true error where a reference exists, else the estimate)")
    ax.set_title("what accuracy costs: every case, kernel and exchange scheme (tools/accuracy-cost)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(png, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
