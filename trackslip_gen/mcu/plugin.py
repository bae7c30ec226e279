"""Build the instruction-count TCG plugin (templates/mcu/insn_count_plugin.c) into build/."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from trackslip_gen.layout import MCU_BUILD, mcu_template

from .firmware import run_tool
from .toolchain import Toolchain, require_toolchain

PLUGIN_SOURCE = "insn_count_plugin.c"
# QEMU_PLUGIN_VERSION the plugin declares; its API subset is that of QEMU 7.2 (Debian 12).
PLUGIN_API_VERSION = 1


def build_plugin(tools: Toolchain | None = None) -> Path:
    """Path of the compiled plugin, compiling it with the host cc unless already cached."""
    tools = tools or require_toolchain()
    source = mcu_template(PLUGIN_SOURCE)
    key = hashlib.sha256(source.read_bytes() + f"{PLUGIN_API_VERSION} {tools.host_cc}".encode())
    path = MCU_BUILD / "plugin" / f"insn_count-{key.hexdigest()[:12]}.so"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        run_tool([tools.host_cc, "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror",
                  f"-DTRACKSLIP_PLUGIN_API_VERSION={PLUGIN_API_VERSION}", source, "-o", partial],
                 "compiling the QEMU instruction-count plugin")
        partial.replace(path)  # atomic: a concurrent run never loads a partial file
    return path
