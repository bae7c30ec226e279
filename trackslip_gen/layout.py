"""Names and places: every file name, output folder, kernel basename, template and build
location of trackslip-gen, each stated once.

The generated tree has one folder per code target (`CODE_TARGETS`: C double, C float32,
Python), holding the kernels ``MODEL_BASENAME`` (``.c``/``.h`` or ``.py``) and, in the C
folders, the controller API ``API_BASENAME`` and the estimator's ``EST_API_BASENAME``
(``.c``/``.h``) over the EKF's kernels ``ESTIMATOR_BASENAME``; beside them the derivation's
audit (`DERIVATION`) and the report page (`REPORT`). A target's folder is also the name of
the simulation backend that runs its code (`BACKENDS`).

Read-only inputs are package data, found through `importlib.resources` so that a wheel
installed anywhere works: the jinja templates (`TEMPLATES`), the committed generated tree
(`GENERATED`), the shipped scenarios (`SCENARIOS`) and the recorded expectations of the
derivation (`EXPECTED`). Outputs are relative paths, so that without ``--out`` they land
under the current directory, never inside the package; compiled libraries are cached in
`cache_dir`.

This module imports nothing of the pipeline (no SymPy, CasADi, NumPy or jinja2), so that
any stage, and the simulation without the derivation, can ask it for a name.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

MODEL_BASENAME = "trackslip_model"  # the generated kernels
ESTIMATOR_BASENAME = "trackslip_estimator"  # the generated EKF, apart (it calls atan2: libm)
API_BASENAME = "trackslip_controller"  # the MCU-facing controller API, in each C folder
EST_API_BASENAME = "trackslip_est"  # the MCU-facing estimator API, beside it
EST_LATE_BASENAME = "trackslip_est_late"  # its late pose fixes and standstill freeze, beside it
API_CONFIG_BASENAME = f"{API_BASENAME}_config"  # the controller API's generated facts (a header)
EST_CONFIG_BASENAME = f"{EST_API_BASENAME}_config"  # and the estimator API's
GENERATED_PACKAGE = "trackslip_gen.generated"  # the committed tree, as shipped
SKID_EST_FOLDER = "skid_est"  # in each C folder: the skid filter's estimator API (api_spec.FILTERS)
# The C libraries of a C folder (the CMake package's targets): name, the paths of its
# sources' basenames in the folder (each .c beside its .h), the library it links against,
# those of its public headers without a source (the generated facts that its headers
# include) and the subfolder of its own headers, found before the folder's ("": none)
C_LIBRARIES = (
    ("model", (MODEL_BASENAME,), None, (), ""),
    ("controller", (API_BASENAME,), "model", (API_CONFIG_BASENAME,), ""),
    ("estimator", (EST_API_BASENAME, EST_LATE_BASENAME, ESTIMATOR_BASENAME), "controller",
     (EST_CONFIG_BASENAME,), ""),
    ("skid_estimator", (f"{SKID_EST_FOLDER}/{EST_API_BASENAME}", f"{SKID_EST_FOLDER}/{EST_LATE_BASENAME}",
                        ESTIMATOR_BASENAME), "controller", (f"{SKID_EST_FOLDER}/{EST_CONFIG_BASENAME}",),
     SKID_EST_FOLDER),
)


def _package_dir(package: str) -> Path:
    """The directory of an installed package (a real directory: wheels install unzipped)."""
    return Path(str(resources.files(package)))


# -- shipped inputs (package data) ---------------------------------------------------------
TEMPLATES = _package_dir("trackslip_gen.templates")
# the committed tree as shipped, or another one (``trackslip generate --out DIR``) that the
# simulation, the API tests and the firmware then use instead
GENERATED = Path(os.environ.get("TRACKSLIP_GENERATED") or _package_dir(GENERATED_PACKAGE)).resolve()
SCENARIOS = _package_dir("trackslip_gen") / "scenarios"  # NAME.toml
EXPECTED = _package_dir("trackslip_gen.derive") / "expected.json"
MCU_TEMPLATES = TEMPLATES / "mcu"  # firmware sources, compiled as they are (and -I)

# -- default outputs, relative to the current directory ------------------------------------
GENERATED_OUT = Path("generated")
BUILD = Path("build")
SIM_OUT = BUILD / "sim"  # one folder per run: TRAJECTORY_FILE, SUMMARY_FILE, figures
BENCH_OUT = BUILD / "bench"  # one JSON file per benchmark
MCU_BUILD = BUILD / "mcu"  # firmware per target, the QEMU plugin, report.json

TRAJECTORY_FILE = "trajectory.csv"
SUMMARY_FILE = "summary.json"  # also a campaign's (trackslip sweep)
ENGINE_FILE = "engine.csv"  # plant.engine = mujoco: what the engine showed (sim.physics)
ESTIMATES_FILE = "estimates.csv"  # the sampled loop of a law with array estimates (the skid law's)

# a campaign's folder (trackslip sweep): its spec and settings, one Parquet file per batch
# of runs, all the runs, SUMMARY_FILE, the report and its FIGURES_DIR
CAMPAIGN_FILE = "campaign.json"
BATCHES_DIR = "batches"
RESULTS_FILE = "results.parquet"
CAMPAIGN_REPORT_FILE = "report.md"


@dataclass(frozen=True)
class CodeTarget:
    """One folder of the generated tree: the emitter's language and the precision of its
    arithmetic (``casadi_real`` in C; Python computes in double)."""

    folder: str
    language: str  # "c" or "python"
    precision: str  # "double" or "float"

    def directory(self, root: Path = GENERATED) -> Path:
        """The folder under ``root`` (default: the committed tree, as shipped)."""
        return root / self.folder

    def files(self, basename: str) -> str:
        """Where the files ``basename`` lie in the repository, as provenance text:
        ``generated/c/trackslip_model.[ch]``, ``generated/python/trackslip_model.py``."""
        suffix = "[ch]" if self.language == "c" else "py"
        return f"{GENERATED_OUT.as_posix()}/{self.folder}/{basename}.{suffix}"


C_DOUBLE = CodeTarget("c", "c", "double")
C_FLOAT = CodeTarget("c_f32", "c", "float")
PYTHON = CodeTarget("python", "python", "double")
CODE_TARGETS = (C_DOUBLE, C_FLOAT, PYTHON)  # the order `trackslip generate` writes them in
C_TARGETS = {t.precision: t for t in CODE_TARGETS if t.language == "c"}  # by precision

# The simulation backends, named by their target's folder: the C targets (the whole loop in
# C), the generated Python module; and the CasADi Functions themselves.
C_BACKENDS = {t.folder: t for t in C_TARGETS.values()}
PYTHON_BACKEND = PYTHON.folder
CASADI_BACKEND = "casadi"
BACKENDS = (*C_BACKENDS, PYTHON_BACKEND, CASADI_BACKEND)

# -- the derivation's audit and the report page, in the generated tree ---------------------
DERIVATION = "derivation"
AUDIT_FILE = "audit.json"
DERIVATION_REPORT_FILE = "report.md"
DERIVATION_REPORT = GENERATED / DERIVATION / DERIVATION_REPORT_FILE  # as shipped
DERIVATION_OUT = GENERATED_OUT / DERIVATION
REPORT = "report"
PAGE_FILE = "README.md"
FIGURES_DIR = "figures"  # beside PAGE_FILE
REPORT_OUT = GENERATED_OUT / REPORT
# the generated C as a CMake package (trackslip_gen.cmake_package), beside the C folders
CMAKE = "cmake"
ZEPHYR = "zephyr"  # generated/zephyr/module.yml: generated/ as a Zephyr module
ZEPHYR_MODULE_FILE = "module.yml"
# MISRA C:2012 compliance of the generated C (`make misra`): the checker's findings as
# JSON and the compliance page rendered from them
MISRA = "misra"
MISRA_JSON_FILE = "report.json"
MISRA_PAGE_FILE = "compliance.md"
MISRA_OUT = GENERATED_OUT / MISRA
# the Frama-C Eva proofs of the API (`make prove`): JSON and the page rendered from it
PROOF = "proof"
PROOF_JSON_FILE = "report.json"
PROOF_PAGE_FILE = "README.md"
PROOF_OUT = GENERATED_OUT / PROOF


def mcu_template(name: str) -> Path:
    """Path of a firmware source in templates/mcu/, which must exist."""
    path = MCU_TEMPLATES / name
    if not path.is_file():
        raise FileNotFoundError(f"firmware template {name!r} not found in {MCU_TEMPLATES}")
    return path


def cache_dir() -> Path:
    """Compiled drivers and libraries: ``$TRACKSLIP_CACHE_DIR``, else the XDG cache."""
    explicit = os.environ.get("TRACKSLIP_CACHE_DIR")
    if explicit:
        return Path(explicit).resolve()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base).resolve() / "trackslip-gen"
