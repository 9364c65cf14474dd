"""Scenarios: their files, the references and checks they are judged by, and the results page."""
