"""``python -m trackslip_gen.mcu`` (``make mcu``): see trackslip_gen.mcu.report."""

import sys

from trackslip_gen.mcu.report import main

sys.exit(main())
