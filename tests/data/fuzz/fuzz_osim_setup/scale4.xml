1<?xml version="1.0"?>
<OpenSimDocument Version="40000">
<ScaleTool name="s">
<mass>70</mass><height>1800</height>
<GenericModelMaker><model_file>m.osim</model_file><marker_set_file>Unassigned</marker_set_file></GenericModelMaker>
<ModelScaler><apply>true</apply><scaling_order>measurements manualScale</scaling_order>
<MeasurementSet><objects><Measurement name="thigh"><apply>true</apply><MarkerPairSet><objects><MarkerPair><markers>A B</markers></MarkerPair></objects></MarkerPairSet><BodyScaleSet><objects><BodyScale name="femur"><axes>X Y Z</axes></BodyScale></objects></BodyScaleSet></Measurement></objects></MeasurementSet>
<ScaleSet><objects><Scale><scales>1 1.1 1</scales><segment>tibia</segment><apply>true</apply></Scale></objects></ScaleSet>
<marker_file>static.trc</marker_file><time_range>0 1</time_range><preserve_mass_distribution>true</preserve_mass_distribution>
</ModelScaler>
<MarkerPlacer><apply>true</apply><IKTaskSet><objects><IKMarkerTask name="A"><weight>1</weight></IKMarkerTask></objects></IKTaskSet><max_marker_movement>-1</max_marker_movement></MarkerPlacer>
</ScaleTool>
</OpenSimDocument>
