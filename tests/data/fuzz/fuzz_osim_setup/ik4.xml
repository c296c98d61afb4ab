0<?xml version="1.0"?>
<OpenSimDocument Version="40000">
<InverseKinematicsTool name="t">
<model_file>m.osim</model_file>
<constraint_weight>Infinity</constraint_weight>
<accuracy>1e-05</accuracy>
<IKTaskSet name="s"><objects>
<IKMarkerTask name="A"><apply>true</apply><weight>10</weight></IKMarkerTask>
<IKCoordinateTask name="knee"><apply>true</apply><weight>1</weight><value_type>manual_value</value_type><value>0.1</value></IKCoordinateTask>
</objects></IKTaskSet>
<marker_file>walk.trc</marker_file>
<time_range>0.5 1.5</time_range>
<output_motion_file>out.mot</output_motion_file>
<report_marker_locations>true</report_marker_locations>
</InverseKinematicsTool>
</OpenSimDocument>
