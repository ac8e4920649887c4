format: cloth_servo_suite.recipe/1
tasks:
  ClothFold-v0:
    method: how
    goal_mode: sequence
    camera: main
    env:
      over_height: 0.02095744399407437
    dictionary:
      kmeans_dims: 64
      seeds: 0-59
      pairs: next
      n_pairs: 5000
      n_words: 300
    params:
      gain: 3.5624769716416624
      stall_speed: 0.40600161793119327
      hold_converged: false
provenance:
  task: ClothFold-v0
  task_env: {}
  search_space:
  - name: goal_mode
    where: recipe
    choices:
    - single
    - sequence
    low: null
    high: null
    log: false
    when: []
    meaning: the goal mode (the task's modes only)
  - name: camera
    where: recipe
    choices:
    - main
    - wide
    low: null
    high: null
    log: false
    when: []
    meaning: the camera of the demonstrations and the servo
  - name: demos
    where: dictionary
    choices:
    - 20
    - 60
    low: null
    high: null
    log: false
    when: []
    meaning: expert demonstrations (seeds 0..demos-1)
  - name: pairs
    where: dictionary
    choices:
    - random
    - final
    - next
    low: null
    high: null
    log: false
    when: []
    meaning: which frames make a word sample
  - name: n_pairs
    where: dictionary
    choices:
    - 5000
    - 15000
    low: null
    high: null
    log: false
    when: []
    meaning: frame pairs sampled
  - name: n_words
    where: dictionary
    choices:
    - 100
    - 300
    - 500
    low: null
    high: null
    log: false
    when: []
    meaning: words of the dictionary
  - name: gain
    where: params
    choices: []
    low: 0.5
    high: 8.0
    log: true
    when: []
    meaning: the servo's gain (1/s)
  - name: stall_speed
    where: params
    choices: []
    low: 0.25
    high: 1.0
    log: true
    when:
    - sequence
    meaning: 'the share of a goal''s first-step speed below which a sequence may move
      on (1: off)'
  - name: hold_converged
    where: params
    choices:
    - false
    - true
    low: null
    high: null
    log: false
    when: []
    meaning: hold still once converged on the last goal
  - name: intermediate_goals
    where: env
    choices:
    - carried
    - lifted+carried
    low: null
    high: null
    log: false
    when:
    - sequence
    meaning: the lay-down's goals before the final one ('+' joins the stages)
  - name: carried_overshoot
    where: env
    choices: []
    low: 0.8
    high: 1.6
    log: false
    when:
    - sequence
    meaning: how far beyond the goal the carried goal holds the edge (cloth lengths)
  - name: over_height
    where: env
    choices: []
    low: 0.01
    high: 0.04
    log: false
    when:
    - sequence
    meaning: the fold's held edge above the table at its 'over' goal (metres)
  kmeans_dims: 64
  validation_seeds:
  - 500
  - 501
  - 502
  - 503
  - 504
  - 505
  - 506
  - 507
  - 508
  - 509
  - 510
  - 511
  - 512
  - 513
  - 514
  - 515
  - 516
  - 517
  - 518
  - 519
  dictionary_seeds:
  - 0
  - 1
  conditions:
  - name: default
  settings:
    trials: 60
    timeout_min: 28.0
    seed: 0
    startup_trials: 5
    validation_seeds:
    - 500
    - 501
    - 502
    - 503
    - 504
    - 505
    - 506
    - 507
    - 508
    - 509
    - 510
    - 511
    - 512
    - 513
    - 514
    - 515
    - 516
    - 517
    - 518
    - 519
    batch: 5
    dictionary_seeds:
    - 0
    - 1
    held_out:
    - 2000
    - 2001
    - 2002
    - 2003
    - 2004
    - 2005
    - 2006
    - 2007
    - 2008
    - 2009
    - 2010
    - 2011
    - 2012
    - 2013
    - 2014
    - 2015
    - 2016
    - 2017
    - 2018
    - 2019
    max_steps: null
  backend:
    backend: local
    workers: 2
    ray_address: null
  trials:
  - number: 0
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 0.6088438751830741
      stall_speed: 0.28209609483742254
      hold_converged: true
      over_height: 0.033344702528495515
    value: 0.003102247045290096
  - number: 1
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.4178685205180317
      stall_speed: 0.256597603385718
      hold_converged: false
      over_height: 0.02850801990624271
    value: 0.6331472459153756
  - number: 2
    state: COMPLETE
    params:
      goal_mode: single
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 300
      gain: 7.7462354440797085
      hold_converged: true
    value: -0.005490556261257596
  - number: 3
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: final
      n_pairs: 15000
      n_words: 500
      gain: 0.6526555230997048
      stall_speed: 0.9678926361648823
      hold_converged: true
      over_height: 0.028145365592351382
    value: 0.0034661595523965867
  - number: 4
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 2.4687589565556967
      hold_converged: false
    value: 0.0020640738464421065
  - number: 5
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.4417439875762073
      stall_speed: 0.2549359166993285
      hold_converged: false
      over_height: 0.010495111203565843
    value: 0.7082172400628274
  - number: 6
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 100
      gain: 6.539071459399221
      stall_speed: 0.5858517459359743
      hold_converged: false
      over_height: 0.012029317112273308
    value: 0.004039170142429354
  - number: 7
    state: COMPLETE
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 100
      gain: 2.8864848322732803
      hold_converged: true
    value: 0.0018036237101554976
  - number: 8
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 5.057146537772715
      stall_speed: 0.4764266886562679
      hold_converged: true
      over_height: 0.010067330478861701
    value: 0.5579273296362202
  - number: 9
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.6632662305665256
      stall_speed: 0.417878183019293
      hold_converged: true
      over_height: 0.01935721190509293
    value: 0.6582503367757596
  - number: 10
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 500
      gain: 1.6469168311019002
      stall_speed: 0.9020488440055004
      hold_converged: false
      over_height: 0.039154028563971606
    value: 0.18267699146019475
  - number: 11
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 2.6905084520479607
      stall_speed: 0.38018412346152586
      hold_converged: true
      over_height: 0.018837151585821367
    value: 0.5831798748902689
  - number: 12
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.241886260773844
      stall_speed: 0.3619555087552606
      hold_converged: true
      over_height: 0.019982730693596476
    value: 0.5330906011393657
  - number: 13
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 4.918618632619114
      stall_speed: 0.6125342670044371
      hold_converged: false
      over_height: 0.017808234834467643
    value: 0.40457849846268235
  - number: 14
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 6.322406209383968
      hold_converged: false
    value: 0.0
  - number: 15
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 1.2117895200358297
      stall_speed: 0.34074102234976333
      hold_converged: false
      over_height: 0.015278842792303191
    value: 0.0
  - number: 16
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 0.9283393615815202
      stall_speed: 0.4757673552332105
      hold_converged: true
      over_height: 0.02381223983367374
    value: 0.0
  - number: 17
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: random
      n_pairs: 15000
      n_words: 100
      gain: 3.783330325679136
      stall_speed: 0.3030728420971287
      hold_converged: true
      over_height: 0.014710660980925223
    value: 0.0
  - number: 18
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 500
      gain: 3.476482773138935
      stall_speed: 0.4272922192306129
      hold_converged: false
      over_height: 0.023173890185530958
    value: 0.1
  - number: 19
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: random
      n_pairs: 15000
      n_words: 300
      gain: 4.5418477491969815
      stall_speed: 0.6966815809700616
      hold_converged: false
      over_height: 0.023307811559605665
    value: 0.5828764531889552
  - number: 20
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 500
      gain: 3.8665913331835493
      stall_speed: 0.2547674421631807
      hold_converged: true
      over_height: 0.013546156428663032
    value: 0.5068730065469276
  - number: 21
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 1.8654495374142077
      stall_speed: 0.2615900520042322
      hold_converged: false
      over_height: 0.028526695170405875
    value: 0.2
  - number: 22
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 5.634727947082552
      stall_speed: 0.32079051435138034
      hold_converged: false
      over_height: 0.030112164952653224
    value: 0.2
  - number: 23
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.628383499640201
      stall_speed: 0.3007406187558841
      hold_converged: false
      over_height: 0.035418686695725725
    value: 0.40659134861020685
  - number: 24
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.3510487917507725
      stall_speed: 0.41601859557574455
      hold_converged: false
      over_height: 0.025740111546404883
    value: 0.6332350435553628
  - number: 25
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 7.6683102159445635
      stall_speed: 0.43229477878325867
      hold_converged: true
      over_height: 0.025137288563317327
    value: 0.3
  - number: 26
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: wide
      demos: 20
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 2.1940568065744492
      stall_speed: 0.5572360489411914
      hold_converged: false
      over_height: 0.017233116570131296
    value: 0.43304688523118773
  - number: 27
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 3.0389145753080298
      stall_speed: 0.39537010237381115
      hold_converged: false
      over_height: 0.019873811966195802
    value: 0.7082365796599661
  - number: 28
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 1.4642627634971734
      stall_speed: 0.5080183578726324
      hold_converged: false
      over_height: 0.021133453296834397
    value: 0.0
  - number: 29
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 100
      gain: 3.368805823002696
      stall_speed: 0.6888061507234473
      hold_converged: false
      over_height: 0.010858060902099124
    value: 0.3579183055395516
  - number: 30
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.407636473144794
      stall_speed: 0.3789818748572853
      hold_converged: false
      over_height: 0.016571704613109937
    value: 0.7583459011072605
  - number: 31
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 6.6579027431130156
      stall_speed: 0.36524965998148706
      hold_converged: false
      over_height: 0.017163692896198925
    value: 0.6080148183816304
  - number: 32
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.5624769716416624
      stall_speed: 0.40600161793119327
      hold_converged: false
      over_height: 0.02095744399407437
    value: 0.8834483301603955
  - number: 33
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.857262592668141
      stall_speed: 0.3835577495032874
      hold_converged: false
      over_height: 0.021078632067393528
    value: 0.7333578844106478
  - number: 34
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 2.7460274646974843
      stall_speed: 0.3861169720068963
      hold_converged: false
      over_height: 0.021482086837648455
    value: 0.0
  - number: 35
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.385891375353995
      stall_speed: 0.34165314480747183
      hold_converged: true
      over_height: 0.015678587785638083
    value: 0.7833147095291592
  - number: 36
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.037326094823578
      stall_speed: 0.31316958073908696
      hold_converged: true
      over_height: 0.016293532604310774
    value: 0.808360818004828
  - number: 37
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 3.28110056560986
      stall_speed: 0.33543023509170034
      hold_converged: true
      over_height: 0.015470747780032445
    value: 0.7082848701547255
  - number: 38
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: final
      n_pairs: 5000
      n_words: 300
      gain: 4.1620880601013175
      stall_speed: 0.2883636943443139
      hold_converged: true
      over_height: 0.013096436824099557
    value: 0.1
  - number: 39
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.112014998080436
      stall_speed: 0.3257567161332403
      hold_converged: false
      over_height: 0.016296782770289193
    value: 0.7833044374098782
  - number: 40
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.2741536552840995
      stall_speed: 0.32832999031639504
      hold_converged: true
      over_height: 0.013349072178057926
    value: 0.6582361740625178
  - number: 41
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 4.5011296026009235
      stall_speed: 0.2764829578425795
      hold_converged: true
      over_height: 0.01605246424049875
    value: 0.608244652059222
  - number: 42
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 100
      gain: 4.5676213887685115
      stall_speed: 0.31266748110082626
      hold_converged: false
      over_height: 0.017652784002096092
    value: 0.4
  - number: 43
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.018251699185209
      stall_speed: 0.3521438522690313
      hold_converged: false
      over_height: 0.016282198093016988
    value: 0.8083420447948646
  - number: 44
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.7343760233837138
      stall_speed: 0.34816539441085836
      hold_converged: true
      over_height: 0.014275152240885297
    value: 0.2
  - number: 45
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.4894442469442915
      hold_converged: true
    value: 0.0
  - number: 46
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 100
      gain: 7.043060322567982
      stall_speed: 0.2857831685794972
      hold_converged: true
      over_height: 0.012002471606355414
    value: 0.2
  - number: 47
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 5.2876603244766045
      stall_speed: 0.4559667491125591
      hold_converged: true
      over_height: 0.01868526933812555
    value: 0.6582316948388764
  - number: 48
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 15000
      n_words: 300
      gain: 5.22634904667745
      stall_speed: 0.3521386562306639
      hold_converged: false
      over_height: 0.011818544498280396
    value: 0.5830329877541933
  - number: 49
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 1.729629980565567
      stall_speed: 0.3228280585628474
      hold_converged: true
      over_height: 0.015844923121030523
    value: 0.2
  - number: 50
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.2500550503833323
      stall_speed: 0.27653496807123623
      hold_converged: false
      over_height: 0.01871958143817912
    value: 0.2
  - number: 51
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.18078438679582
      stall_speed: 0.40183306472178143
      hold_converged: false
      over_height: 0.016423660662581555
    value: 0.7583468889732159
  - number: 52
    state: PRUNED
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 300
      gain: 3.295493510084661
      stall_speed: 0.40068675900989187
      hold_converged: false
      over_height: 0.01515083499479771
    value: 0.2
  - number: 53
    state: PRUNED
    params:
      goal_mode: sequence
      camera: wide
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 500
      gain: 3.79305584100289
      stall_speed: 0.3547470822748899
      hold_converged: false
      over_height: 0.018300286253923874
    value: 0.5
  - number: 54
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: random
      n_pairs: 5000
      n_words: 300
      gain: 5.174518974336358
      hold_converged: false
    value: 0.0
  - number: 55
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.6767737668842724
      stall_speed: 0.43888916002353795
      hold_converged: true
      over_height: 0.020200714425368832
    value: 0.8083974608008259
  - number: 56
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.6250310468828513
      stall_speed: 0.45351815411414537
      hold_converged: true
      over_height: 0.021494626063198883
    value: 0.8584264337001783
  - number: 57
    state: COMPLETE
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.4331065957978844
      stall_speed: 0.5051001830385121
      hold_converged: true
      over_height: 0.022180003973240374
    value: 0.8334301575023916
  - number: 58
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 2.80774406015824
      hold_converged: true
    value: 0.0
  - number: 59
    state: PRUNED
    params:
      goal_mode: single
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 4.586623847876304
      hold_converged: true
    value: 0.0
  chosen:
    number: 32
    value: 0.8834483301603955
    params:
      goal_mode: sequence
      camera: main
      demos: 60
      pairs: next
      n_pairs: 5000
      n_words: 300
      gain: 3.5624769716416624
      stall_speed: 0.40600161793119327
      hold_converged: false
      over_height: 0.02095744399407437
    latency_median_ms: 1.5817
  held_out:
    seeds: 2000-2019
    success_rate: 0.8
    normalized_performance: 0.8528795950317445
  package_version: 0.3.0
