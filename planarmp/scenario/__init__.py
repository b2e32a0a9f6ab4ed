"""Scenarios: the TOML format and its parser (`scene`), scenarios built in Python (`code`), polygon
clean-up (`polygons`) and the importers of outside problems (`tpcap`, `kinematic_chain`,
`omplapp`)."""
