"""The report: figures from stats.json and the HTML/PDF rendering."""
