# The core: four libraries, one folder each, each folder its include prefix.
#   base/   (gantry_base)  errors, unit conversions, input and output files, checksums, ConfigNode
#   brdf/   (brdf_core)    the reflectance maths and its file formats
#   qc/     (brdf_qc)      the QC figures, their uncertainty and verdicts
#   gantry/ (gantry_core)  kinematics, constraints, motion and scan planning
# In the fuzz build (scripts/fuzz) each compiles only its file formats and what their readers fill.
add_subdirectory(base)
add_subdirectory(brdf)
add_subdirectory(qc)
add_subdirectory(gantry)
