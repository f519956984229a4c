"""The user study of §4: design, rating form, collector, analysis and report."""
