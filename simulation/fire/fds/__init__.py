"""FDS (NIST's Fire Dynamics Simulator) files in and out.

* ``export_fds(env, out_dir, params)`` writes an FDS input for an environment (``export``);
* ``import_devc(folder)`` turns FDS thermocouple output into a ``FireField`` (``importer``);
  ``import_slice(folder)`` does the same from a temperature slice, through ``fdsreader``
  (``slices``; the optional extra ``firenav[fds]``);
* ``read_namelist`` / ``read_devc_csv`` / ``write_devc_csv`` read and write the file formats
  (``namelist``, ``devc``); ``FDS_KEYWORDS`` lists the namelist groups and keys used.

``FireParams(source="fds:PATH")`` makes ``fire_for`` import PATH instead of running the model.
"""
from simulation.fire.fds.devc import DevcTable, read_devc_csv, write_devc_csv
from simulation.fire.fds.export import chid_for, device_sites, export_fds, fds_input
from simulation.fire.fds.importer import fire_from_source, import_devc
from simulation.fire.fds.namelist import FDS_KEYWORDS, Group, parse_groups, read_namelist
from simulation.fire.fds.slices import field_from_slice, import_slice

__all__ = ["DevcTable", "FDS_KEYWORDS", "Group", "chid_for", "device_sites", "export_fds", "fds_input",
           "field_from_slice", "fire_from_source", "import_devc", "import_slice", "parse_groups", "read_devc_csv",
           "read_namelist", "write_devc_csv"]
