# cli: filled in by its step (see docs/architecture.md)
