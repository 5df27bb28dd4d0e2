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


def tetra_section(ax, out, field, normal_axis, at, half_width, axes, vmax, label):
    """The slab |x[normal_axis] − at| < half_width of a run's last saved state (Tet4), drawn on the
    axes (i, j) in mm: the tetrahedra coloured by the cell field `field` (up to vmax), black those
    past their limit (status > 0), the spheres of converted ones white. Returns the colour scale."""
    import meshio
    import numpy as np

    blocks = frames(out, "blocks")
    if not blocks:
        return None
    m = meshio.read(blocks[-1][1])
    tets = m.cells_dict["tetra"]
    value = np.ravel(m.cell_data_dict[field]["tetra"])
    status = np.ravel(m.cell_data_dict["status"]["tetra"])
    c = m.points[tets].mean(1)
    i, j = axes
    slab = np.abs(c[:, normal_axis] - at) < half_width
    scale = ax.scatter(c[slab, i] * 1e3, c[slab, j] * 1e3, c=np.minimum(value[slab], vmax), s=8, cmap="YlOrRd", vmin=0,
                       vmax=vmax, marker="s")
    past = slab & (status > 0)
    ax.scatter(c[past, i] * 1e3, c[past, j] * 1e3, c="black", s=8, marker="s")
    particles = frames(out, "particles")
    if particles and vtu_point_count(particles[-1][1]):
        p = meshio.read(particles[-1][1]).points
        near = np.abs(p[:, normal_axis] - at) < half_width
        ax.scatter(p[near, i] * 1e3, p[near, j] * 1e3, facecolors="white", edgecolors="black", s=6, linewidths=0.3)
    ax.figure.colorbar(scale, ax=ax, shrink=0.8, label=label)
    return scale
