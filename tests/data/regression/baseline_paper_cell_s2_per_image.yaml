# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/tmp.3WEtxUTEae/baseline_paper_cell_s2_per_image"
  method: "baseline per_image"
frames:
  - {name: "camera/global_0", kind: camera, parent: "world", pose: {translation_m: [0.03478839484227021, -0.9355834343355571, 0.8851921613231095], quaternion_wxyz: [0.5189604095793319, -0.7847797581748093, 0.28251054408380505, -0.18705244432995888]}}
  - {name: "target/tool_grid", kind: target, parent: "flange", pose: {translation_m: [-0.11230469855524763, -0.11625713839499492, -0.029124293666230722], quaternion_wxyz: [-0.9999060418681068, -0.002562227896108125, 0.008856923399379896, -0.010143832202955574]}}
  - {name: "camera/global_1", kind: camera, parent: "world", pose: {translation_m: [1.7007440489839243, -0.9750272774299721, 0.8064400109392392], quaternion_wxyz: [0.5475516428339188, -0.7636627717881576, -0.2805698188236448, 0.19567050411334902]}}
  - {name: "camera/arm", kind: hand_eye, parent: "flange", pose: {translation_m: [0.06107338555599554, -0.049372629648723805, 0.05982499808719183], quaternion_wxyz: [0.7071162508723534, 0.0419410347573895, 0.005253295902184362, 0.7058328132340339]}}
  - {name: "object/box@session_0", kind: object, parent: "world", pose: {translation_m: [0.8498858789156576, 0.04997345276276329, 0.00020583945423991308], quaternion_wxyz: [-0.9945437397835839, 0.0008394315820079996, 0.0003549670777345745, -0.10431643691324968]}}
outliers: []
baseline:
  global_objects:
    - {name: "object/box@session_0", pose: {translation_m: [0.8517409687276047, 0.06055084608031652, -0.009354094794833456], quaternion_wxyz: [0.9945778772140991, 0.006094872026034663, -0.003836728173367345, 0.10374477436577947]}}
  spread:
    - {frame: "global:object/box@session_0", samples: 2, translation_std_mm: [9.551899391916548, 1.8846544390922317, 7.942042670750653], rotation_rms_deg: 0.475890208825641}
    - {frame: "object/box@session_0", samples: 30, translation_std_mm: [2.0080501892553264, 1.684020198516218, 1.8135459314175337], rotation_rms_deg: 0.8057358717691357}
    - {frame: "target/tool_grid", samples: 9, translation_std_mm: [7.8407414522828764, 6.825284491208383, 5.932232207315565], rotation_rms_deg: 0.7437489633634633}
  notes: []
