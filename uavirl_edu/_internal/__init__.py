"""Plumbing no paper section owns: atomic writes, pickle-free loading, argument checks, lazy
namespaces, fast mode, the paper's numbering and the training callbacks."""
