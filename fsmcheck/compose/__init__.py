"""Composition of machines into systems (synchronous cascade, interleaving)."""
