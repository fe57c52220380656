"""Golden-picture harness and the synthetic scenes it is tried on."""
