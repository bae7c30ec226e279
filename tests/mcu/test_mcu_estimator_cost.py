"""The estimator kernels counted alone on the Cortex-M4F (`bench.estimator_cost`): the count
is the kernel's, not the harness's."""

from __future__ import annotations

import json

from trackslip_gen import committed, layout
from trackslip_gen.bench import estimator_cost
from trackslip_gen.docs.bench_pages import DATA
from trackslip_gen.emit import kernels
from trackslip_gen.functions import model_functions

MCU_JSON = DATA / "mcu.json"  # make mcu's committed figures, the API around the kernels


def test_each_port_gets_its_own_stretch_of_the_buffer():
    assert estimator_cost._offsets((("s", 7), ("P", 28), ("dt", 1), ("p", 4))) == ([0, 7, 35, 36], 40)


def test_a_kernel_counted_alone_runs_its_operations_and_less_than_the_api_around_it(toolchain,
                                                                                     tmp_path):
    """Each call the same count (straight-line code), at least one instruction per operation
    of the IR (-ffp-contract=off: nothing fused), below make mcu's count of the API call that
    wraps the same kernel (docs/data/bench/mcu.json), and the skid filter's prediction
    (7 states) dearer than the slip filter's (5)."""
    table = committed.python_module(layout.ESTIMATOR_BASENAME).KERNELS
    functions = model_functions()
    api = json.loads(MCU_JSON.read_text())["targets"][estimator_cost.TARGET]["instructions"]
    counted = {}
    for name in ("trackslip_estimator_predict", "trackslip_skid_estimator_predict"):
        _, inputs, outputs = table[name]
        counts = estimator_cost.kernel_instructions(name, inputs, outputs, tmp_path)
        (kernel,) = kernels([functions[name]])
        assert len(set(counts)) == 1 and counts[0] >= kernel.operation_count, (name, counts)
        counted[name] = counts[0]
    assert counted["trackslip_estimator_predict"] < api["estimator_predict"]["median"]
    assert counted["trackslip_skid_estimator_predict"] > counted["trackslip_estimator_predict"]
