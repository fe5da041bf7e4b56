"""Tables of the paper and ISO 8608, shipped with the package."""
