"""Hook-load simulator runner: builds the FMUs and drives co-simulations of them."""
