"""Helpers shared by the scoring scripts: atomic output and the scored commit."""
import os
import subprocess
import tempfile


def write_atomic(path, write):
    """Writes `path` through write(file) into a temporary file renamed over it."""
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".tmp",
                                     newline="") as f:
        write(f)
    os.replace(f.name, path)


def commit():
    """The repository's HEAD commit, with "-dirty" when tracked files changed; None without git."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        head = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return head + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return None
