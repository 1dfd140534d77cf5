"""The `aisle` command line: one module per subcommand, and the plots and reports only it draws."""
