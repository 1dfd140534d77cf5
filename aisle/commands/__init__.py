"""The subcommands: each module registers its flags with ``add_parser`` and runs with ``run``."""
