"""Build the HTML book from the chapters' STORED outputs, executing nothing.

Usage: python tools/build_stored.py [OUTPUT]   (default _build/stored)

The book lands in ``OUTPUT/_build/html``. ``make test`` uses it for the
offline and browser checks: nbval has already shown that the stored outputs
are what the code produces, so executing every chapter again is not needed.
The configuration is ``_config.yml`` with execution switched off; nothing
else differs from ``make book``'s build.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def stored_config(output: Path) -> Path:
    """Write ``_config.yml`` with execution off into ``output``; return its path."""
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
    config.setdefault("execute", {})["execute_notebooks"] = "off"
    local = config.get("sphinx", {}).get("local_extensions") or {}
    for name, path in local.items():  # paths are relative to the config file
        local[name] = str((ROOT / path).resolve())
    output.mkdir(parents=True, exist_ok=True)
    path = output / "_config_stored.yml"
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return path


def main(output: Path) -> int:
    # a fresh build: images and pages of removed figures and chapters must not linger
    shutil.rmtree(output / "_build", ignore_errors=True)
    config = stored_config(output)
    command = [str(Path(sys.executable).parent / "jupyter-book"), "build", str(ROOT),
               "--config", str(config), "--path-output", str(output),
               "--warningiserror", "--keep-going", "--all", "--quiet"]
    return subprocess.call(command, cwd=ROOT)


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "_build" / "stored"
    sys.exit(main(out.resolve()))
