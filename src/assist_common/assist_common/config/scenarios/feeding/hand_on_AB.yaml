# §1.3.6 case 2: right hand centred on segment AB (the aligned case, escape loop).
human: {right_hand: {center: [0.0, 0.44, 0.45]}}
