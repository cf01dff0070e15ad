"""File formats: CSV traces and routes, TOML parameters, gains JSON, atomic writes, input errors."""
