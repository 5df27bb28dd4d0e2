"""A scene cut short: its directory copied (mesh scripts and particle files with it, earlier
outputs and meshes left out) and its [time] end_time replaced. Shared by the scripts that run one
scene several ways and compare the outputs (cli_determinism.py, cli_ranks.py)."""
import re
import shutil
from pathlib import Path


def cut_scene(scene: Path, end_time: str, into: Path) -> Path:
    """Copies scene's directory to `into` (emptied first) with end_time = END_TIME; returns the
    copy's scene file. Raises ValueError unless the scene has exactly one end_time line."""
    shutil.rmtree(into, ignore_errors=True)
    shutil.copytree(scene.parent, into, ignore=shutil.ignore_patterns("out", "out_*", "*.msh"))
    text = (into / scene.name).read_text()
    text, n = re.subn(r"(?m)^end_time\s*=\s*[0-9.eE+-]+", f"end_time = {end_time}", text)
    if n != 1:
        raise ValueError(f"the scene has {n} end_time lines, not one")
    (into / scene.name).write_text(text)
    return into / scene.name
