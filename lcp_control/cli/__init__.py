"""The command line: ``lcp-bench`` and its subcommands."""
