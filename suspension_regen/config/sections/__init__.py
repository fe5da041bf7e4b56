"""The schema's sections, one module per owning block, each holding its keys and defaults."""
