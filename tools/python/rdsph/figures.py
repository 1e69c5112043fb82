"""rdsph.figures — the pictures of rdsph's studies, from their CSV files.

    python3 -m rdsph.figures converge CONVERGE.csv PNG   (rdsph converge)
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
    if len(argv) != 4 or argv[1] != "converge":
        print(__doc__, file=sys.stderr)
        return 2
    converge(argv[2], argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
