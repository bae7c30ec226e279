"""The committed generated tree, shipped as ``trackslip_gen.generated``.

Written by ``trackslip generate`` (c/, c_f32/, python/), ``trackslip derive``
(derivation/) and ``trackslip report`` (report/); never edited by hand.
"""
