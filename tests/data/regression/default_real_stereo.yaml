# per-snapshot frames: left out (real data)
# cellcal frames (docs/format.md): each frame's pose in its parent, parent_from_frame.
format: 1
kind: result
provenance:
  dataset: "/tmp/cellcal_test_1bpThJ/dataset"
frames:
  - {name: "camera/left", kind: camera, parent: "world", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
  - {name: "camera/right", kind: camera, parent: "world", pose: {translation_m: [0.08364888015326208, -0.0006902133611085976, -0.0012207018289164134], quaternion_wxyz: [0.9999959640028863, -0.0010790242608564897, -0.0015818364675286342, 0.0020989230506792767]},
      sigma_rotation_deg: [0.11545672183258728, 0.10538370731916051, 0.02221907276266059], sigma_translation_mm: [0.16924017849800757, 0.13943131821981078, 0.6140497983480525],
      covariance: [4.060627766325524e-06, 1.1758313198780948e-07, 2.50508027753737e-07, 5.640605424000959e-08, -2.0999083849054145e-08, -2.9168394995684813e-07, 1.1758313198780957e-07, 3.3829975284075943e-06, 3.795899053538815e-09, 3.534635506881373e-08, 8.340356180329782e-09, -9.031033674309512e-08, 2.50508027753736e-07, 3.795899053539572e-09, 1.5038571934973857e-07, 6.51608876018214e-09, 4.576030987583324e-09, -2.8911484719834488e-08, 5.6406054240009684e-08, 3.534635506881439e-08, 6.5160887601822695e-09, 2.864223801803747e-08, -2.247312734211618e-09, -4.099922941116364e-08, -2.099908384905406e-08, 8.340356180329766e-09, 4.576030987583283e-09, -2.247312734211711e-09, 1.9441092500514132e-08, 9.490064362648175e-09, -2.9168394995684855e-07, -9.031033674309537e-08, -2.8911484719834663e-08, -4.0999229411164026e-08, 9.490064362648095e-09, 3.770571548512839e-07]}
  - {name: "target/chess", kind: target, parent: "board/board", pose: {translation_m: [0, 0, 0], quaternion_wxyz: [1, 0, 0, 0]}}
outliers: []
solver:
  usable: true
  termination: "Function tolerance reached. |cost_change|/cost: 2.820389e-14 <= 1.000000e-12"
  initial_cost: 715.0951551259916
  final_cost: 1338.2560833002217
  iterations: 206
  rounds: 51
  seconds: 0.305877833
  residuals: 2828
  sigma0: 1.0019695844870868
  parameters: 162
  linear_solver: SPARSE_NORMAL_CHOLESKY
intrinsics:
  refined: false
  cameras:
    left: {width_px: 640, height_px: 480, fx_px: 534.1321203558483, fy_px: 534.1867268700681, cx_px: 342.8440752552148, cy_px: 233.71872813986448, distortion: [-0.27588115545931796, 0.004848517870712356, 0.0012515759213968455, 1.5215763037467191e-05, 0.18014028230013276], sigma: {source: declared, fx_px: 0.6266484597916188, fy_px: 0.6361849278127103, cx_px: 0.580793522641104, cy_px: 0.645100121592076, distortion: [0.006786437386294285, 0.05204184884117758, 0.00014370713943617335, 0.00017593920169608506, 0.11143519325928038]}}
    right: {width_px: 640, height_px: 480, fx_px: 541.0135328596125, fy_px: 540.3217904897841, cx_px: 329.09844088401417, cy_px: 246.1286872761739, distortion: [-0.2937791230844212, 0.14579561490602544, -0.0006669542115489973, 0.0006708939828047054, -0.07008823766269623], sigma: {source: declared, fx_px: 0.9273639003430105, fy_px: 0.8814863691489814, cx_px: 0.8785999273935701, cy_px: 0.9151326734298815, distortion: [0.00542771900778386, 0.02476704618712541, 0.00017163580459724563, 0.0004004927303051008, 0.03572131963730049]}}
unknowns:
  - {label: "view/right@1/chess", kind: "view_effect", owner: 1, values: [0.999999900561709, -0.0004448383383966051, 3.144252969709888e-05, 2.6055600301082395e-06, 2.782324931257091e-06, 3.18073020589859e-05, 0.00015233427391708252]}
  - {label: "view/right@2/chess", kind: "view_effect", owner: 3, values: [0.9999995507438146, 0.0007422890554231634, -0.00046367603855752875, 0.00036403799040838437, 4.071264152326949e-05, 6.461833956774823e-05, 4.397816167435866e-05]}
  - {label: "view/right@3/chess", kind: "view_effect", owner: 5, values: [0.9999992197896446, 0.0009838582080769001, 0.00076622344107403, 7.310791786294487e-05, 2.568353168823247e-05, 3.159210707218004e-05, -0.0002809521725370594]}
  - {label: "view/right@4/chess", kind: "view_effect", owner: 7, values: [0.9999994979165088, -0.0008679831446907505, 0.0004958557721196577, -6.99931823336082e-05, 8.284152431897478e-05, 1.642734945138833e-05, -0.00010163430012805844]}
  - {label: "view/right@5/chess", kind: "view_effect", owner: 9, values: [0.9999994640976737, 0.0005645522481352609, 0.0008619613582902103, -0.00010053725724822801, 0.00016711517914438107, -9.784241150758388e-05, -0.00018312817666159205]}
  - {label: "view/right@6/chess", kind: "view_effect", owner: 11, values: [0.9999994525447662, 0.00030026951880265094, 0.0009763642813766627, 0.00022685056186839774, -1.1236721849293839e-05, 0.0002298672059976985, 0.00012001327168830791]}
  - {label: "view/right@7/chess", kind: "view_effect", owner: 13, values: [0.999999457035134, 0.0009770148060492094, 0.00035084250440893267, 9.100023973157124e-05, 9.544373134270474e-06, 5.060719507233185e-05, 0.00021934557778768187]}
  - {label: "view/right@8/chess", kind: "view_effect", owner: 15, values: [0.9999989283700175, 0.00020969256930374657, -0.0011963780739939046, -0.0008172926945278808, 6.782475124811251e-05, 0.00012677549412459425, -2.0989018584372948e-05]}
  - {label: "view/right@9/chess", kind: "view_effect", owner: 17, values: [0.9999995441945161, 0.0006647339574532587, -0.0006710602867139285, -0.0001393470929403097, 1.6713015212126424e-05, 4.0871035244745535e-06, 3.306660665606248e-05]}
  - {label: "view/right@11/chess", kind: "view_effect", owner: 19, values: [0.9999995565277323, -5.628037778819287e-05, -0.0009314054300942874, 0.00012751777865078313, 1.0561550428829143e-05, 1.5720941960840595e-05, 6.853792267001977e-05]}
  - {label: "view/right@12/chess", kind: "view_effect", owner: 21, values: [0.9999996919484098, 0.0003812053902169755, 0.000685663152645031, -2.5526022828812106e-05, 8.214449202362154e-05, -0.00010037304797211456, -0.00012297608137765313]}
  - {label: "view/right@13/chess", kind: "view_effect", owner: 23, values: [0.9999999883632167, -5.392232879432701e-05, 0.00010043403189590534, 0.00010138517513068641, 2.675902400568815e-05, 3.700136364799935e-05, 0.00010709673931385129]}
  - {label: "view/right@14/chess", kind: "view_effect", owner: 25, values: [0.9999992730152116, -0.0005952741584379606, -0.0010147985371208818, 0.0002642000268093854, 9.185593535547184e-06, -1.0745501604205898e-05, 1.68246428085864e-05]}
coverage:
  left: {cells_seen: 29, cells: 40, min_radius: 0.010640321865036174, max_radius: 0.6616250240921839}
  right: {cells_seen: 29, cells: 40, min_radius: 0.031023701379470085, max_radius: 0.8087748929770715}
reprojection_rms_px:
  overall: {points: 1375, rms_px: 0.16298657125312183}
  per_camera:
    left: {points: 687, rms_px: 0.12655367634937048}
    right: {points: 688, rms_px: 0.1926086168306282}
  per_target:
    chess: {points: 1375, rms_px: 0.16298657125312183}
  per_snapshot:
    1: {points: 106, rms_px: 0.15086614965909487}
    2: {points: 96, rms_px: 0.18915637396740176}
    3: {points: 108, rms_px: 0.1657329672853776}
    4: {points: 108, rms_px: 0.15142709662039802}
    5: {points: 105, rms_px: 0.1480795981073162}
    6: {points: 108, rms_px: 0.18487972230374017}
    7: {points: 105, rms_px: 0.14990355035179334}
    8: {points: 107, rms_px: 0.2416932702493855}
    9: {points: 105, rms_px: 0.14590508169292185}
    11: {points: 108, rms_px: 0.12687093596225824}
    12: {points: 108, rms_px: 0.1561770109134759}
    13: {points: 103, rms_px: 0.1505194298818266}
    14: {points: 108, rms_px: 0.12511391263421254}
noise:
  mode: estimated
  variance_iterations: 48
  groups:
    - {name: "camera/left pixels", unit: "px", declared: 0.3, estimated: 0.1299787710707241, used: 0.1299787710707241, agrees_with_declared: false, sigma_of_estimate: 0.002552125476819002, redundancy: 1302.4528727298948, residuals: 1374, estimable: true, oblique_px: 0, frame_px: 0}
    - {name: "camera/right pixels", unit: "px", declared: 0.3, estimated: 0.1331137909515413, used: 0.1331137909515413, agrees_with_declared: false, sigma_of_estimate: 0.002611548721219945, redundancy: 1304.8216747974275, residuals: 1376, estimable: true, oblique_px: 0.04869263518333016, frame_px: 0}
    - {name: "camera/right view rotation", unit: "deg", declared: 0.04663536898253457, estimated: 0.07617857905333149, used: 0.07617857905333149, agrees_with_declared: false, sigma_of_estimate: 0.011052347803141939, redundancy: 29.30640968984805, residuals: 39, estimable: true}
    - {name: "camera/right view translation", unit: "mm", declared: 0.10083327019965828, estimated: 0.13129109903189426, used: 0.10083327019965828, agrees_with_declared: true, sigma_of_estimate: 0.01752662532589877, redundancy: 31.348525571134918, residuals: 39, estimable: true}
robot_corrections: []
dropped_fraction: 0.020655270655270654
dropped_snapshots: []
dropped_images: []
dropped:
  - {snapshot: 1, camera: right, target: chess, point: 27, error_px: 1.795004459134686}
  - {snapshot: 1, camera: right, target: chess, point: 45, error_px: 2.756543337284297}
  - {snapshot: 2, camera: left, target: chess, point: 0, error_px: 5.273912973526114}
  - {snapshot: 2, camera: left, target: chess, point: 9, error_px: 3.6642649973469545}
  - {snapshot: 2, camera: left, target: chess, point: 18, error_px: 4.223588686805352}
  - {snapshot: 2, camera: left, target: chess, point: 27, error_px: 4.298521545545442}
  - {snapshot: 2, camera: left, target: chess, point: 36, error_px: 1.7241056577638858}
  - {snapshot: 2, camera: left, target: chess, point: 45, error_px: 6.30892018010813}
  - {snapshot: 2, camera: right, target: chess, point: 0, error_px: 5.2943695704226545}
  - {snapshot: 2, camera: right, target: chess, point: 9, error_px: 3.4978823820813547}
  - {snapshot: 2, camera: right, target: chess, point: 18, error_px: 5.256426876653235}
  - {snapshot: 2, camera: right, target: chess, point: 27, error_px: 3.5178815723147276}
  - {snapshot: 2, camera: right, target: chess, point: 36, error_px: 4.12909180967958}
  - {snapshot: 2, camera: right, target: chess, point: 45, error_px: 4.320393681092831}
  - {snapshot: 5, camera: right, target: chess, point: 9, error_px: 1.961695678695986}
  - {snapshot: 5, camera: right, target: chess, point: 27, error_px: 2.336987078156159}
  - {snapshot: 5, camera: right, target: chess, point: 45, error_px: 3.502264863016108}
  - {snapshot: 7, camera: left, target: chess, point: 44, error_px: 1.1100187004699396}
  - {snapshot: 7, camera: right, target: chess, point: 26, error_px: 1.0304476336451782}
  - {snapshot: 7, camera: right, target: chess, point: 44, error_px: 1.504060583173115}
  - {snapshot: 8, camera: left, target: chess, point: 45, error_px: 0.46819828504389327}
  - {snapshot: 9, camera: left, target: chess, point: 8, error_px: 0.7483599627418778}
  - {snapshot: 9, camera: left, target: chess, point: 26, error_px: 1.333997643865796}
  - {snapshot: 9, camera: left, target: chess, point: 44, error_px: 1.46836976290945}
  - {snapshot: 13, camera: left, target: chess, point: 17, error_px: 1.0485903093389237}
  - {snapshot: 13, camera: left, target: chess, point: 26, error_px: 0.8801142145834765}
  - {snapshot: 13, camera: left, target: chess, point: 35, error_px: 0.7819120464332113}
  - {snapshot: 13, camera: left, target: chess, point: 44, error_px: 3.163065440482544}
  - {snapshot: 13, camera: right, target: chess, point: 44, error_px: 3.809058758564409}
drop_influence:
  all_shift_sigmas: 0.20306524892319985
  all_moved: "camera/right.ry"
  sets_not_weighed: 0
  sets:
    - {snapshot: 2, camera: left, points: 6, shift_sigmas: 0.0402683968187957, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 2, camera: right, points: 6, shift_sigmas: 0.04937566136562431, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: left, points: 4, shift_sigmas: 0.11568250085923569, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 5, camera: right, points: 3, shift_sigmas: 0.04228993055964714, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 9, camera: left, points: 3, shift_sigmas: 0.09210840525191753, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 1, camera: right, points: 2, shift_sigmas: 0.05300523891725212, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: right, points: 2, shift_sigmas: 0.06193068174098532, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 7, camera: left, points: 1, shift_sigmas: 0.04529856369879296, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 8, camera: left, points: 1, shift_sigmas: 0.031871896708987546, moved: "camera/right.ry", misfit: false, whole_image: false, at_edge: false}
    - {snapshot: 13, camera: right, points: 1, shift_sigmas: 0.014020201219610392, moved: "camera/right.rx", misfit: false, whole_image: false, at_edge: false}
residual_structure:
  - {camera: "left", views: 13, ratio: 0.2052710402010834, threshold_ratio: 1.569369979935993, shared_rms_px: 0.01984290260883176, rotation_rms_deg: 0.0044233449148626544, translation_rms_mm: 0.008112633399500118, temporal_correlation: 0.12147861146763317, significant: false, modelled: false}
  - {camera: "right", views: 13, ratio: 4.084443876605278, threshold_ratio: 1.569369979935993, shared_rms_px: 0.10710849706752115, rotation_rms_deg: 0.04663536898253457, translation_rms_mm: 0.10083327019965828, temporal_correlation: -0.04815596248818024, significant: true, modelled: true}
uncertainty:
  variance_factor: 1.0039430482372254
  scaled_by: a-posteriori variance factor s0^2
  inflated_by_cross_validation: 1
  seconds: 0.002948768
  strong_correlations: []
  learned_noise:
    - {group: "camera/right view rotation", dof: 23.753447638657804, factor: 1.0919394494712564}
  intrinsics_considered: true
  from_intrinsics:
    - {frame: camera/right, translation_share: 0.9260217447110828, rotation_share: 0.9488343175209424}
points: []
verdict:
  rating: "use with caution"
  suspect: false
  reasons:
    - {severity: "use with caution", finding: "camera/left pixels: estimated 0.13 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera/right pixels: estimated 0.133 px, 0.4x the declared 0.3 px (the estimate was used)", advice: "declare the smaller pixel_noise_px"}
    - {severity: "use with caution", finding: "camera right: its views of the moving board are shifted as a whole, by 0.11 px on average, 5x the shift its pixel noise allows", advice: "check that the cameras were triggered together (a time offset, or a rolling shutter with a moving board, shifts whole views); hold the board still for each snapshot"}
    - {severity: "note", finding: "camera right: its 13 views of the moving target share errors that independent pixel noise does not explain: the part a small pose shift of each view fits is 4.1x what noise gives (0.11 px RMS per corner, 0.047 deg / 0.10 mm per axis); modelled as a per-view effect of 0.076 deg / 0.10 mm per axis (learned), so each view's shared error counts once in the sigmas", advice: ""}
    - {severity: "note", finding: "the sigmas were not tested on held-out snapshots", advice: "run solve with --cross_validate to test them"}
