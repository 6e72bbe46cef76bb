# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_yZte0w/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08364888015326209, -0.0006902133611084709, -0.0012207018289164583], quaternion_wxyz: [0.9999959640028863, -0.0010790242608563296, -0.0015818364675286428, 0.0020989230506793526]},
      sigma_rotation_deg: [0.11545672183131038, 0.10538370731972499, 0.02221907276269419], sigma_translation_mm: [0.16924017849986345, 0.13943131822119045, 0.6140497983475027],
      covariance: [4.060627766235706e-06, 1.1758313189537737e-07, 2.5050802774909394e-07, 5.640605425319508e-08, -2.0999083864215267e-08, -2.916839499504669e-07, 1.1758313189537537e-07, 3.3829975284438355e-06, 3.7958990476634305e-09, 3.534635506808282e-08, 8.340356164660176e-09, -9.031033673800728e-08, 2.5050802774909585e-07, 3.795899047663531e-09, 1.5038571935019338e-07, 6.516088760837172e-09, 4.576030986784161e-09, -2.891148471946661e-08, 5.640605425319533e-08, 3.53463550680824e-08, 6.516088760837207e-09, 2.8642238018665637e-08, -2.2473127350396704e-09, -4.099922941281805e-08, -2.0999083864215604e-08, 8.340356164660019e-09, 4.576030986784142e-09, -2.2473127350395777e-09, 1.9441092500898874e-08, 9.490064363749521e-09, -2.91683949950469e-07, -9.031033673800715e-08, -2.8911484719466833e-08, -4.099922941281754e-08, 9.490064363749648e-09, 3.7705715485060877e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 4.655341e-14 <= 1.000000e-12"
  initial_cost: 715.0951550052175
  final_cost: 1338.2560833002335
  iterations: 206
  rounds: 51
  seconds: 0.253765288
  residuals: 2828
  sigma0: 1.0019695844870913
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203558483, fy_px: 534.1867268700681, cx_px: 342.8440752552148, cy_px: 233.71872813986448, distortion: [-0.27588115545931796, 0.004848517870712374, 0.0012515759213968455, 1.5215763037467145e-05, 0.18014028230013274], sigma: {source: declared, fx_px: 0.6266484597916003, fy_px: 0.6361849278126929, cx_px: 0.5807935226420053, cy_px: 0.6451001215912662, distortion: [0.006786437386294407, 0.05204184884117847, 0.00014370713943617186, 0.00017593920169608682, 0.11143519325928164]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602547, -0.0006669542115489972, 0.0006708939828047054, -0.07008823766269626], sigma: {source: declared, fx_px: 0.9273639003431609, fy_px: 0.881486369149221, cx_px: 0.8785999273970342, cy_px: 0.9151326734315657, distortion: [0.005427719007784532, 0.02476704618712963, 0.00017163580459724745, 0.00040049273030512, 0.03572131963730727]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999900561709, -0.00044483833839669134, 3.144252969675359e-05, 2.605560030246083e-06, 2.782324931279427e-06, 3.180730205897518e-05, 0.00015233427391716318]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.9999995507438146, 0.0007422890554231402, -0.0004636760385574782, 0.0003640379904083608, 4.071264152329763e-05, 6.461833956776117e-05, 4.39781616743307e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992197896446, 0.0009838582080768854, 0.0007662234410740928, 7.310791786303963e-05, 2.568353168828317e-05, 3.159210707223791e-05, -0.00028095217253722003]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994979165088, -0.0008679831446906797, 0.0004958557721196853, -6.999318233350626e-05, 8.284152431897528e-05, 1.6427349451404493e-05, -0.00010163430012817193]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994640976737, 0.0005645522481352953, 0.0008619613582902105, -0.00010053725724843888, 0.00016711517914439324, -9.784241150778904e-05, -0.00018312817666164602]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994525447662, 0.0003002695188024619, 0.0009763642813767525, 0.00022685056186839888, -1.1236721849287086e-05, 0.00022986720599758935, 0.0001200132716884216]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.999999457035134, 0.0009770148060490559, 0.00035084250440873275, 9.100023973164326e-05, 9.544373134324073e-06, 5.0607195072623485e-05, 0.00021934557778776888]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989283700175, 0.00020969256930371857, -0.0011963780739939578, -0.0008172926945279463, 6.782475124811384e-05, 0.00012677549412470166, -2.0989018584344314e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995441945161, 0.0006647339574533736, -0.0006710602867137286, -0.00013934709294034404, 1.6713015212079793e-05, 4.087103524467463e-06, 3.306660665606502e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995565277323, -5.628037778809167e-05, -0.0009314054300943136, 0.0001275177786506993, 1.0561550428867281e-05, 1.5720941960837393e-05, 6.853792267000455e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996919484099, 0.00038120539021714274, 0.0006856631526450691, -2.5526022829034066e-05, 8.21444920236665e-05, -0.00010037304797211683, -0.00012297608137767436]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999883632167, -5.392232879439416e-05, 0.00010043403189572664, 0.00010138517513071494, 2.6759024005722637e-05, 3.700136364802799e-05, 0.00010709673931393346]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.9999992730152116, -0.0005952741584381609, -0.0010147985371209403, 0.0002642000268092738, 9.185593535568228e-06, -1.0745501604217524e-05, 1.6824642808582893e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865036174, max_radius: 0.6616250240921839}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.13121462923055682}
  per_camera:
    left: {points: 687, rms_px: 0.1265536763493721}
    right: {points: 688, rms_px: 0.13570916904542366}
  per_target:
    chess: {points: 1375, rms_px: 0.13121462923055682}
  per_snapshot:
    1: {points: 106, rms_px: 0.14001312834044155}
    2: {points: 96, rms_px: 0.13853384438454294}
    3: {points: 108, rms_px: 0.12603381286520435}
    4: {points: 108, rms_px: 0.142383259442478}
    5: {points: 105, rms_px: 0.11523689141963235}
    6: {points: 108, rms_px: 0.12095407981290203}
    7: {points: 105, rms_px: 0.12261449805793283}
    8: {points: 107, rms_px: 0.14690743020963754}
    9: {points: 105, rms_px: 0.1400929854452369}
    11: {points: 108, rms_px: 0.10795540514918213}
    12: {points: 108, rms_px: 0.1405765437053732}
    13: {points: 103, rms_px: 0.1475387981121572}
    14: {points: 108, rms_px: 0.10930658570424735}
noise:
  mode: estimated
  variance_iterations: 48
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.12997877107072334, used: 0.12997877107072334, agrees_with_declared: false, sigma_of_estimate: 0.0025521254768189868, redundancy: 1302.452872729893, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.13311379095153883, used: 0.13311379095153883, agrees_with_declared: false, sigma_of_estimate: 0.002611548721219897, redundancy: 1304.8216747974257, residuals: 1376, estimable: true, oblique_px: 0.048692635183332486, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.04663536898252636, estimated: 0.07617857905333407, used: 0.07617857905333407, agrees_with_declared: false, sigma_of_estimate: 0.01105234780314256, redundancy: 29.30640968984719, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10083327019971935, estimated: 0.13129109903189962, used: 0.10083327019971935, agrees_with_declared: true, sigma_of_estimate: 0.017526625325898743, redundancy: 31.348525571135376, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.9102408056681965}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.836406887462486}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273912973526114}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6642649973469545}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.223588686805352}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298521545545513}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241056577639011}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.308920180108255}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.250957156784137}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.448604035826541}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.2260919635630785}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.507894501717516}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.149907617028958}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.372256102863326}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 2.0488806543086135}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.484755309074371}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.7000860728270553}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1100187004701934}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0672201268231278}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.550766804513959}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.468198285043756}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7483599627419417}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.3339976438658525}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.4683697629095067}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.0485903093391}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.880114214583339}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7819120464332987}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.1630654404823995}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.8636034034336677}
drop_influence:
  all_shift_sigmas: 0.20306524892332586
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.040268396818845836, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.04937566136568137, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11568250085930368, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.04228993055969249, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09210840525194477, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.0530052389172595, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.0619306817410074, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.04529856369881704, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.0318718967090115, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.014020201219624582, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.20527104020140458, threshold_ratio: 1.569369979935993, shared_rms_px: 0.01984290260884718, rotation_rms_deg: 0.004423344914862167, translation_rms_mm: 0.008112633399504826, temporal_correlation: 0.1214786114690503, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876602807, threshold_ratio: 1.569369979935993, shared_rms_px: 0.10710849706748832, rotation_rms_deg: 0.04663536898252636, translation_rms_mm: 0.10083327019971935, temporal_correlation: -0.048155962487757636, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0039430482372345
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.004079936
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.75344763865674, factor: 1.0919394494712609}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9260217447104342, rotation_share: 0.9488343175327197}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.133 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
