<?xml version="1.0" encoding="UTF-8" standalone="yes" ?>
<!DOCTYPE boost_serialization>
<boost_serialization signature="serialization::archive" version="9">
<tracklets class_id="0" tracking_level="0" version="0">
	<count>2</count>
	<item_version>1</item_version>
	<item class_id="1" tracking_level="0" version="1">
		<objectType>Car</objectType>
		<h>1.7</h>
		<w>1.6</w>
		<l>4.2</l>
		<first_frame>0</first_frame>
		<poses class_id="2" tracking_level="0" version="0">
			<count>2</count>
			<item_version>2</item_version>
			<item class_id="3" tracking_level="0" version="2">
				<tx>13.0</tx><ty>-3.9</ty><tz>-0.8</tz><rx>0</rx><ry>0</ry><rz>-1.57</rz>
				<state>1</state><occlusion>0</occlusion><occlusion_kf>0</occlusion_kf><truncation>0</truncation>
				<amt_occlusion>-1</amt_occlusion><amt_occlusion_kf>-1</amt_occlusion_kf><amt_border_l>-1</amt_border_l><amt_border_r>-1</amt_border_r><amt_border_kf>-1</amt_border_kf>
			</item>
			<item>
				<tx>12.0</tx><ty>-3.9</ty><tz>-0.8</tz><rx>0</rx><ry>0</ry><rz>-1.57</rz>
				<state>1</state><occlusion>1</occlusion><occlusion_kf>0</occlusion_kf><truncation>0</truncation>
			</item>
		</poses>
		<finished>1</finished>
	</item>
	<item>
		<objectType>Cyclist</objectType>
		<h>1.8</h><w>0.5</w><l>1.8</l>
		<first_frame>1</first_frame>
		<poses><count>1</count><item_version>2</item_version>
			<item><tx>20</tx><ty>2</ty><tz>-0.7</tz><rx>0</rx><ry>0</ry><rz>0.1</rz><state>2</state><occlusion>0</occlusion><truncation>0</truncation></item>
		</poses>
		<finished>1</finished>
	</item>
</tracklets>
</boost_serialization>
