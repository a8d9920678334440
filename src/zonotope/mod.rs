//! Zonotopes.
