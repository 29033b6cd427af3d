"""Package data: jinja2 templates, one folder per output."""
