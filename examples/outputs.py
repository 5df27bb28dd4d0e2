"""Reading femdem's outputs from the example scripts (Debian's python3 with matplotlib, meshio)."""
import csv
import xml.etree.ElementTree as ET
from pathlib import Path


def frames(out, kind):
    """[(time, path)] of a run's VTU series: kind "blocks" or "particles"."""
    out = Path(out)
    pvd = out / f"{kind}.pvd"
    if not pvd.exists():
        return []
    root = ET.parse(pvd).getroot()
    return [(float(d.get("timestep")), out / d.get("file")) for d in root.iter("DataSet")]


def vtu_point_count(path):
    """NumberOfPoints of a VTU file (meshio cannot read a file with no cells: a run's first frames
    have no particles)."""
    head = Path(path).read_text()[:4096]
    i = head.find('NumberOfPoints="')
    return int(head[i + 16:head.index('"', i + 16)]) if i >= 0 else 0


def history(out):
    """history.csv as a list of dicts of floats."""
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(Path(out) / "history.csv"))]


def line_chart(path, x, y, xlabel, ylabel, title, size=(6, 3.5), dpi=120):
    """One curve on a gridded chart, written to path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=size)
    ax.plot(x, y)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
