"""Physics studies: what the model does where the paper does not say (time step, hard-disk limit)."""
