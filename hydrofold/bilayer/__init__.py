"""PEGDA/PPGDMA (hydrophilic/hydrophobic) bilayers of the second paper.

NumPy/SciPy only: the analytic diffusion–bending model (:mod:`.analytic`), inverse design
(:mod:`.design`), its figures (:mod:`.figures`), the 1D finite-strain arc (:mod:`.arc`), the
plate runs' records (:mod:`.plate_records`) and the plate study's report
(:mod:`.plate_study`). For the FE models: the layers' names and parameters
(:mod:`.layers`), the measurements of a deformed body (:mod:`.measure`, on dolfinx
Functions), the 3D strip (:mod:`.strip_fem`), the free-swelling plates (:mod:`.plates`),
water uptake (:mod:`.diffusion`) and sequential actuation (:mod:`.sequential`).
"""
