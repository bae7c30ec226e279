"""The documentation site's generated pages (``docs/reference/``, ``docs/benchmarks/``).

Each page is rendered from the thing it documents: the command line from its argparse
parser (`cli_reference`), the scenario keys from the schema dataclasses
(`scenario_reference`), the generated functions from their ``KERNELS`` layout and
docstrings and the API's error codes from `trackslip_gen.api_spec` (`api_reference`), the
make targets from the Makefile (`make_reference`), the modules from their docstrings
(`module_reference`), the benchmark pages from the benchmarks' JSON committed under
``docs/data/bench/`` (`bench_pages`). `site` writes them all (``make docs``, which then runs
``mkdocs build --strict``; `mkdocs_hook` adds generated/'s reports to the site); ``tests/docs``
regenerates them into a temporary folder and fails when the committed pages differ.
"""
