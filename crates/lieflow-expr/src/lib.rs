//! Model files for lieflow: a TOML format with expressions compiled to a tape and evaluated over the engine's scalar types.
