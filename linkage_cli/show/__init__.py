"""What the user sees: tables and JSON, batch checks, figures of the mappings, pictures of
the mechanism and its motion.  Matplotlib is imported only by the modules that draw."""
