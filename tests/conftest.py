"""Hypothesis profiles: ``--hypothesis-profile=triage`` reports a failing example
without shrinking it (shrinking a slow geometric example can take minutes).

``examples(n)``: the number of examples of a heavy property test, n in the default
run (which must stay within a few minutes on two cores) and THOROUGH times n with
``LINKAGE_THOROUGH=1`` in the environment."""

import os

from hypothesis import Phase, settings

#: how many times more examples the heavy property tests draw with LINKAGE_THOROUGH=1
THOROUGH = 4


def examples(n: int) -> int:
    return n * THOROUGH if os.environ.get("LINKAGE_THOROUGH") == "1" else n

settings.register_profile(
    "triage", phases=[Phase.explicit, Phase.reuse, Phase.generate], print_blob=True, database=None
)
