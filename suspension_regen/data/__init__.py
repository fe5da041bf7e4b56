"""Tables of the paper and ISO 8608, shipped with the package (read with importlib.resources)."""

__all__: list[str] = []
