"""representations: sparse feature coders (tile coding, Kanerva, selective Kanerva)."""
