"""Hypothesis profiles: ``--hypothesis-profile=triage`` reports a failing example
without shrinking it (shrinking a slow geometric example can take minutes)."""

from hypothesis import Phase, settings

settings.register_profile(
    "triage", phases=[Phase.explicit, Phase.reuse, Phase.generate], print_blob=True, database=None
)
