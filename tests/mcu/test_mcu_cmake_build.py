"""make mcu's firmware through the generated CMake package (trackslip_gen.mcu.cmake_build):
the generated sources become the package's targets, the result is the direct build's, and
a package that lost a source breaks the firmware's build (the package cannot rot)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from trackslip_gen import layout, mcu
from trackslip_gen.mcu import cmake_build, report
from trackslip_gen.mcu.closed_loop import API_SOURCES, EST_SOURCES, GENERATED_F32


def test_generated_sources_become_the_packages_targets():
    own = Path("templates/mcu/closed_loop.c")
    sources = [own, *(GENERATED_F32 / n for n in (*API_SOURCES, *EST_SOURCES))]
    rest, libraries = cmake_build.package_targets(sources)
    assert rest == [own]
    assert libraries == ["trackslip::controller_f32", "trackslip::model_f32",
                         "trackslip::estimator_f32"]
    assert cmake_build.package_targets([layout.C_DOUBLE.directory() / API_SOURCES[0]])[1] == [
        "trackslip::controller"]


@pytest.fixture()
def cmake(toolchain: mcu.Toolchain) -> None:
    if not cmake_build.available():
        pytest.skip("cmake not found")


def test_the_size_probe_links_the_packages_libraries_as_the_direct_build(cmake, tmp_path,
                                                                         monkeypatch):
    through = report.controller_size("cortex-m4f", tmp_path / "cmake")
    built = tmp_path / "cmake" / "cortex-m4f" / "size_probe_derived"
    link = (built / "cmake" / "build" / "CMakeFiles" / "size_probe_derived.dir" / "link.txt").read_text()
    assert "libtrackslip_controller_f32.a" in link and "libtrackslip_model_f32.a" in link
    assert (built / "obj" / "trackslip_controller.su").is_file()  # for the stack analysis
    monkeypatch.setattr(cmake_build, "available", lambda: False)
    direct = report.controller_size("cortex-m4f", tmp_path / "direct")
    assert through["linked"] == direct["linked"] and through["linked_text"] == direct["linked_text"]


def test_a_package_without_the_controller_breaks_the_firmware(cmake, tmp_path, monkeypatch):
    """The mutation: the package's controller library lost its source."""
    copy = tmp_path / "generated"
    for folder in (layout.C_DOUBLE.folder, layout.C_FLOAT.folder, layout.CMAKE):
        shutil.copytree(layout.GENERATED / folder, copy / folder)
    lists = copy / layout.CMAKE / "CMakeLists.txt"
    text = lists.read_text()
    source = f'"${{TRACKSLIP_GENERATED}}/{layout.C_FLOAT.folder}/{layout.API_BASENAME}.c"'
    assert source in text
    lists.write_text(text.replace(source, f'"${{TRACKSLIP_GENERATED}}/{layout.C_FLOAT.folder}/'
                                          f'{layout.MODEL_BASENAME}.c"'))
    monkeypatch.setattr(cmake_build, "PACKAGE", copy / layout.CMAKE)
    with pytest.raises(mcu.BuildError, match="cmake"):
        report.controller_size("cortex-m4f", tmp_path / "build")
