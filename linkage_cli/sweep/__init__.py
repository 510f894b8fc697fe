"""Design sweeps: solve every variant of a mechanism file over ranges of its numbers.

``variants`` (the parameters and the mechanism of one variant) -> ``rows`` (one
variant solved into a row of the table) -> ``engines`` (chunks of variants on a
local pool or a Dask cluster) -> ``store`` (the folder: chunks done, tables) ->
``query`` (``--where``) and ``figures`` (heat maps and line plots); ``run`` ties them.
"""
