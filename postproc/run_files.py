"""Reading and writing the files of a run folder, shared by the post-processing scripts."""
import os


def key_values(path):
    """The `key = value` lines of summary.txt, force_stats.txt, recirculation.txt (empty if absent)."""
    values = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if " = " in line:
                    k, v = line.rstrip("\n").split(" = ", 1)
                    values[k] = v
    return values


def write_atomically(path, data):
    """Writes text or bytes under a temporary name, then renames: never a half-written file."""
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)
    os.replace(tmp, path)
